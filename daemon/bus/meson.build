# Owned by the bus work; filled in as it lands.
