# Owned by the store work; filled in as it lands.
