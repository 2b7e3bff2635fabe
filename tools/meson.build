# calib-wizard: the command-line client.  Everything but main() lives in a
# static library so that tests/cli/ can test the parsing and rendering.
subdir('calib_wizard')
