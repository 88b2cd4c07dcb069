//! Results for people and scripts: the simulation's and the fit's JSON, CSV and thesis-format
//! tables, the HTML report and its figures, and the files of a report directory.

pub mod batch;
pub mod determination;
pub mod directory;
pub mod figures;
pub mod fit;
pub mod html;
pub mod model_view;
pub mod provenance;
pub mod scene;
pub mod simulation;
pub mod static_fit;
pub mod static_html;
pub mod statics;
pub mod viewer;
