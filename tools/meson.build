# calib-wizard
