//! model-tool: OpenSim-style musculoskeletal models of the shoulder girdle.
//!
//! Data flows one way. Each layer uses only itself and the layers before it (checked by
//! `tests/layers.rs`):
//!
//! 1. `diagnostic`, `output`, `numeric`, `parallel`: positioned messages, atomic writes, generic
//!    numerics, work over items in parallel with the sequential result;
//! 2. `format`: XML text ↔ `Document`, and the table files (targets, poses, reference lengths);
//! 3. `model`: the compiled, validated model; `load` reads and compiles a file;
//! 4. `kinematics`: forward kinematics and the ellipsoid constraint solve;
//! 5. `path`: muscle paths over their obstacles, lengths and moment arms; `inspect` reports them;
//! 6. `muscle`: Hill-type curves and the fibre–tendon equilibrium;
//! 7. `dynamics`: mass matrix and the apparatus KKT solve;
//! 8. `exercise`: the posture search and one exercise end to end;
//! 9. `simulation`, `static_simulation`: a set of target exercises, by either method;
//! 10. `fit`: the parameter fit and its write-back;
//! 11. `export`, `report`, `import`: other tools' formats, the outputs for people and scripts;
//! 12. `default_model`: the recipe of `models/shoulder_girdle.xml`;
//! 13. the command line (`src/cli`, in the binary).

pub mod default_model;
pub mod diagnostic;
pub mod dynamics;
pub mod exercise;
pub mod export;
pub mod fit;
pub mod format;
pub mod import;
pub mod inspect;
pub mod kinematics;
pub mod load;
pub mod model;
pub mod muscle;
pub mod numeric;
pub mod output;
pub mod parallel;
pub mod path;
pub mod report;
pub mod simulation;
pub mod static_simulation;

pub use load::{LoadError, Loaded, load_model, load_model_text};
