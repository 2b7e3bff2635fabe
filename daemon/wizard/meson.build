# Owned by the wizard work; filled in as it lands.
