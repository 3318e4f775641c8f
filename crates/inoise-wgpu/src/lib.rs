//! A wgpu compute harness: it opens adapters of any backend, runs one compute dispatch and
//! returns what it wrote. It knows no noise.
