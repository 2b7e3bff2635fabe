project('accelcal', 'cpp', 'c',
    version: '0.1.0',
    license: 'LGPL-2.1-or-later',
    meson_version: '>= 1.0.0',
    default_options: [
        # Meson 1.0 (Debian 12) has no 'c++2b' choice; the flag is added below.
        'cpp_std=none',
        'warning_level=3',
        'werror=true',
        'buildtype=debugoptimized',
        'b_ndebug=if-release',
    ])

cxx = meson.get_compiler('cpp')
if get_option('fuzzing')
    # Coverage feedback for libFuzzer in every library the targets link.
    add_project_arguments('-fsanitize=fuzzer-no-link', language: ['cpp', 'c'])
endif
# C++23 as g++ 12 has it: std::expected, std::span, designated initialisers.
add_project_arguments('-std=c++2b', language: 'cpp')
add_project_arguments(cxx.get_supported_arguments([
        '-Wshadow',
        '-Wnon-virtual-dtor',
        '-Wformat=2',
        '-Wimplicit-fallthrough',
        '-Wundef',
        '-Wno-missing-field-initializers',
    ]), language: 'cpp')
# On 32-bit ARM, g++ notes each std::span or iterator of Eigen vectors passed
# by value that GCC 7.1 changed the passing of: every object linked here is
# built by one compiler, so there is no old ABI to meet, and the notes would
# only bury real diagnostics.
if host_machine.cpu_family() == 'arm'
    add_project_arguments('-Wno-psabi', language: 'cpp')
endif
# 32-bit glibc targets (armhf on Debian 12) default to a 32-bit time_t: ask for
# the 64-bit one (glibc >= 2.34; it needs _FILE_OFFSET_BITS=64, which meson
# always sets), so calibration dates past 2038 format and parse.  No library
# we link has time_t in its ABI.
if cxx.sizeof('time_t', prefix: '#include <time.h>') < 8
    add_project_arguments('-D_TIME_BITS=64', language: 'cpp')
endif

# Every dependency is a Debian package found through pkg-config.  Header-only
# third-party code is marked 'system' so its warnings do not fail our build.
eigen_dep = dependency('eigen3', version: '>= 3.4', include_type: 'system')
fmt_dep = dependency('fmt', version: '>= 9')
json_dep = dependency('nlohmann_json', version: '>= 3.11', include_type: 'system')
inih_dep = dependency('INIReader', version: '>= 55')
cli11_dep = dependency('CLI11', version: '>= 2.1', include_type: 'system')
systemd_dep = dependency('libsystemd', version: '>= 252')
iio_dep = dependency('libiio', version: '>= 0.24')
threads_dep = dependency('threads')

conf = configuration_data()
conf.set_quoted('ACCELCAL_VERSION', meson.project_version())
conf.set_quoted('ACCELCAL_SYSCONFDIR', get_option('prefix') / get_option('sysconfdir'))
conf.set_quoted('ACCELCAL_RUNSTATEDIR', '/run')
conf.set_quoted('ACCELCAL_LOCALSTATEDIR', get_option('prefix') / get_option('localstatedir'))
configure_file(output: 'accelcal-config.h', configuration: conf)
config_inc = include_directories('.')

python3 = find_program('python3')

# The public C headers (include/accelcal/): the readings socket's wire format
# (wire.h), which the daemon's encoder and the client library share, and the
# client library's API (client.h).
accelcal_inc = include_directories('include')
wire_dep = declare_dependency(include_directories: accelcal_inc)

subdir('daemon')
# The client library of the readings socket (C, for applications).
subdir('lib')
# The Python module accelcal (pure Python).
subdir('python')
subdir('tools')
subdir('conf')
if get_option('tests').allowed()
    subdir('tests')
endif

summary({
    'prefix': get_option('prefix'),
    'sysconfdir': get_option('sysconfdir'),
    'tests': get_option('tests').allowed(),
    'kernel rig': get_option('kernel-rig').allowed(),
}, section: 'accelcal')
