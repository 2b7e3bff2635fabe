# libFuzzer targets for every parser that takes outside input.  Built only in
# a clang build with -Dfuzzing=true (scripts/fuzz.sh sets one up); each target
# also runs over its seed corpus as an ordinary test in every build, so the
# corpora are parsed on every change even where libFuzzer is not available.
fuzz_targets = {
    'capture_json': [capture_dep],
    'recording': [capture_dep],
    'calibration_store': [store_dep],
    'daemon_config': [store_dep],
    'client_command': [stream_dep],
    'start_options': [bus_dep],
    'client_library': [declare_dependency(link_with: libaccelcal_objects, dependencies: libm)],
}

if get_option('fuzzing')
    fuzz_link_args = ['-fsanitize=fuzzer']
    fuzz_main = []
else
    fuzz_link_args = []
    fuzz_main = files('replay_main.cpp')
endif

foreach name, deps : fuzz_targets
    exe = executable('fuzz_' + name, ['fuzz_' + name + '.cpp'] + fuzz_main,
        dependencies: deps,
        link_args: fuzz_link_args)
    if not get_option('fuzzing')
        test('fuzz-corpus-' + name, exe,
            args: [meson.current_source_dir() / 'corpus' / name],
            suite: 'unit')
    endif
endforeach
