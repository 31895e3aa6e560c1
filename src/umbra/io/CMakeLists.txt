# io module
