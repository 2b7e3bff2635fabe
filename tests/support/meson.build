# Shared test support code
