# End-to-end tests are added below.
