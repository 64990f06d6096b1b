"""Running work: signals as exceptions and clean pools (interrupts), progress between kernel
chunks (progress), the process-pool and Dask executors shared by campaign and fragility
(executors)."""
