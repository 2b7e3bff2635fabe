# calib-wizard, the command-line client, with its man pages (and accelcald's)
# and its bash completion.
subdir('calib_wizard')

install_man(files('../docs/man/calib-wizard.1', '../docs/man/accelcald.8'))

bash_completion = dependency('bash-completion', required: false)
if bash_completion.found()
    completions_dir = bash_completion.get_variable(pkgconfig: 'completionsdir',
        pkgconfig_define: ['datadir', get_option('prefix') / get_option('datadir')])
else
    completions_dir = get_option('datadir') / 'bash-completion' / 'completions'
endif
install_data('completion/calib-wizard', install_dir: completions_dir)
