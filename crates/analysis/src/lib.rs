//! Pure analyses of laboratory and simulated test series (thresholds, elastic constants,
//! strength envelopes, the b-value of a magnitude distribution). No dependency on the engine, so it serves laboratory files too.

pub mod b_value;
pub mod count_rates;
pub mod count_thresholds;
pub mod elastic;
pub mod envelope;
pub mod segmented;
pub mod strain_thresholds;
