# Owned by the service work; filled in as it lands.
