//! The twin's appearance-realism measure: render random scenes in an arena, run the real detector
//! on the unwarped frames, and score its boxes against the renderer's ground truth (precision,
//! recall and mean IoU, by distance band and truncation, and false positives from what stands
//! beyond the walls). The detector was trained on real frames only, so these figures say how far
//! rendered frames are from real ones. Beside it, how far two detector runtimes agree on the same
//! frames, and the perception model fitted to the detector on rendered scenes ([`fit_detector`]),
//! with its check against the detector on fresh ones ([`check_fit`]).

mod agreement;
mod fit;
mod matching;
mod report;
mod scenes;
mod stream;

pub use agreement::{AGREEMENT_IOU, AgreementReport, FrameAgreement, agreement, compare_frame};
pub use fit::{
    ASPECT_FROM, CheckBin, DetectorSetup, FitCheck, FitTally, HEIGHT_FROM_PX, VISIBLE_FROM,
    check_fit, fit_detector,
};
pub use matching::{Match, iou, match_boxes};
pub use report::{
    BandReport, EvalReport, FULL_VIEW_FRACTION, FalsePositiveCauses, IOU_THRESHOLD, NEAR_M,
    ON_ROBOT_IOU, Tally, evaluate,
};
pub use scenes::{EvalScene, random_scene};
pub use stream::{SceneFrame, SceneStream};
