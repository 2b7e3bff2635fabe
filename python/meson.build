# The Python module accelcal: pure Python over the readings socket, no
# build step (tests put this folder on PYTHONPATH).  Typed (py.typed).
# Installed for the system's python3 (Debian: /usr/lib/python3/dist-packages),
# not for whichever python3 comes first on PATH.
pymod = import('python')
py_installation = pymod.find_installation('/usr/bin/python3', pure: true, required: false)
if not py_installation.found()
    py_installation = pymod.find_installation('python3', pure: true)
endif
py_installation.install_sources(
    files('accelcal/__init__.py', 'accelcal/_protocol.py', 'accelcal/py.typed'),
    subdir: 'accelcal', pure: true)
python_module_dir = meson.current_source_dir()
