# systemd, D-Bus, polkit, udev files
