//! What the drives measured and where to drive next (the paper's §3.3, issue 17): every
//! cell-heading's class on the site (`classes`), how much of the map each class covers and on
//! what its cost rests (`coverage`), and a survey route that drives the classes still missing
//! (`targets` finds stretches to drive, `select` chooses them within a length budget, `route`
//! connects them on the platform's map and writes the plan).

pub mod classes;
pub mod coverage;
pub mod files;
pub mod route;
pub mod select;
pub mod targets;

pub use classes::ClassGrid;
pub use coverage::{Basis, Coverage, coverage};
pub use route::{SurveyOptions, SurveyPlan, plan_survey};
