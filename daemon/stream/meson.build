# Owned by the stream work; filled in as it lands.
