//! Experiments that drive the layers below: the likelihood probe, GPU/CPU agreement, the lifting table, the benchmarks, the demo's sequence.

pub mod agreement;
pub mod baselines;
pub mod demo;
pub mod knn_bench;
pub mod lift_experiment;
pub mod likelihood_bench;
pub mod prior_holdout;
pub mod probe;
