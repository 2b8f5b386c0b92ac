"""Unit-free numeric kernels (SI floats and ndarrays, batch axis first, no I/O)."""
