# Owned by the capture work; filled in as it lands.
