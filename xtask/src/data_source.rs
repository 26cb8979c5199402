//! The stages' inputs from data/ (or `--data DIR`): the one [`Source`] that
//! reads a disk. Each stage's handle on the inputs records what it reached
//! (`Inputs::for_stage`), so that the stage's cache key is exactly what it read.

use pipeline::{Inputs, Source};

use crate::{paths, provenance};

/// data/ as the stages see it.
pub struct DataDir;

impl Source for DataDir {
    fn read(&self, file: &str) -> anyhow::Result<Vec<u8>> {
        paths::read_data_bytes(file)
    }

    fn exists(&self, file: &str) -> bool {
        paths::data_exists(file)
    }

    fn shown(&self, file: &str) -> String {
        paths::shown(&paths::data(file))
    }
}

/// The inputs of data/, loaded and validated once, with the code version.
pub fn load() -> anyhow::Result<Inputs> {
    Inputs::load(Box::new(DataDir), provenance::code_version()?)
}
