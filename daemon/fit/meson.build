# Owned by the fit work; filled in as it lands.
