# The Python module accelcal: pure Python over the readings socket, no
# build step (tests put this folder on PYTHONPATH).  Typed (py.typed).
py_installation = import('python').find_installation('python3', pure: true)
py_installation.install_sources(
    files('accelcal/__init__.py', 'accelcal/_protocol.py', 'accelcal/py.typed'),
    subdir: 'accelcal', pure: true)
python_module_dir = meson.current_source_dir()
