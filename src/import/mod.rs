//! Reading other tools' model files into the model-tool format.

pub mod osim;
