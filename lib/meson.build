# libaccelcal: the C client library of the readings socket
# (include/accelcal/client.h, libaccelcal(3)).  Plain C and libc only, so
# applications in any language get it without libstdc++; exports exactly
# what the version script lists (hidden by default, ACCELCAL_EXPORT marks
# the definitions).
libaccelcal_soversion = '0'
libaccelcal_version = '0.3.0'
libaccelcal_map = files('libaccelcal.sym')
libm = meson.get_compiler('c').find_library('m', required: false)

# Compiled once: the objects make the shared library, and the fuzz target
# (tests/fuzz) links them to reach the hidden accelcal_fuzz_feed().
libaccelcal_objects = static_library('accelcal-objects',
    'client.c', 'connection.c', 'json_scan.c', 'wire_decode.c',
    pic: true,
    include_directories: accelcal_inc,
    c_args: ['-D_GNU_SOURCE', '-DACCELCAL_BUILDING_LIBRARY'],
    gnu_symbol_visibility: 'hidden',
    dependencies: libm,
    override_options: ['c_std=c11'])
libaccelcal = shared_library('accelcal',
    link_whole: libaccelcal_objects,
    version: libaccelcal_version,
    soversion: libaccelcal_soversion,
    link_args: ['-Wl,--version-script=' + (meson.current_source_dir() / 'libaccelcal.sym')],
    link_depends: libaccelcal_map,
    dependencies: libm,
    # Also what the build tree's accelcal-uninstalled.pc puts on -I.
    include_directories: accelcal_inc,
    install: true)

install_headers('../include/accelcal/client.h', '../include/accelcal/wire.h',
    subdir: 'accelcal')

import('pkgconfig').generate(libaccelcal,
    name: 'accelcal',
    filebase: 'accelcal',
    description: 'Client library for the accelcald readings socket')

libaccelcal_dep = declare_dependency(link_with: libaccelcal, include_directories: accelcal_inc)
# The same objects linked into a program: calib-wizard carries its copy, so
# that it runs without libaccelcal0 installed (a workstation's offline fit)
# and, in the build tree, as another user from a clone others cannot enter.
libaccelcal_static_dep = declare_dependency(link_with: libaccelcal_objects,
    include_directories: accelcal_inc, dependencies: libm)
install_man(files('../docs/man/libaccelcal.3'))
