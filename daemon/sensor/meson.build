# Reading and its correction (reading.h, correction.h): what a sample becomes
# on its way to the socket and the bus.  Its own small library so that the
# stream and bus layers get the type without linking libiio.
reading_sources = files('correction.cpp')
reading_deps = [base_dep, fit_dep]

# The sample-source seam (sample_source.h) and its libiio implementation.
# Two sources, one per mode, over one device handle (iio_device.h): buffered
# capture and polled raw attributes.  Only the iio_*.cpp files include <iio.h>;
# the rest is pure and unit-tested.
sensor_sources = files(
    'iio_buffered_source.cpp',
    'iio_device.cpp',
    'iio_gyro.cpp',
    'iio_polled_source.cpp',
    'iio_text.cpp',
    'inv_mpu6050_family.cpp',
    'scan_element.cpp',
    'timestamp_tracker.cpp',
)

sensor_deps = [base_dep, iio_dep, fmt_dep]

reading_lib = static_library('accel_reading', reading_sources,
    include_directories: daemon_incs, dependencies: reading_deps)
reading_dep = declare_dependency(link_with: reading_lib,
    include_directories: daemon_incs, dependencies: reading_deps)

sensor_lib = static_library('accel_sensor', sensor_sources,
    include_directories: daemon_incs, dependencies: sensor_deps)
sensor_dep = declare_dependency(link_with: sensor_lib,
    include_directories: daemon_incs, dependencies: sensor_deps)
