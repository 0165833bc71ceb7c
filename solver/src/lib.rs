//! Safe wrappers of SUNDIALS IDA and CVODE.
