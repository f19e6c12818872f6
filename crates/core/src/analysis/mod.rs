//! Analyses of trajectories: spectra, correlations, sections, Lyapunov exponents, the 0-1
//! test, period detection and the classification of motion.
//!
//! # Signal analyses
//! The modules below work on sampled data only (slices of `f64`, or of points for a section)
//! and know nothing of the system that produced them:
//!
//! - [`spectrum`]: one-sided PSD (windowed periodogram, Welch), normalised so that the
//!   rectangle-rule integral `df * sum psd` is the (window-weighted) mean square, in
//!   `unit^2 / Hz`; dB relative to `1 unit^2 / Hz`.
//! - [`lines`]: discrete lines standing above the local median floor, and the broadband
//!   fraction of the power.
//! - [`comfort`]: ISO 2631-1 frequency weightings and evaluation values (r.m.s., MTVV, VDV,
//!   crest factor) with the comfort reactions of Annex C.
//! - [`autocorr`]: normalised biased autocorrelation `R(k dt)`, `R(0) = 1`, via zero-padded FFT.
//! - [`zero_one`]: the Gottwald-Melbourne 0-1 test (correlation method) on one sample per
//!   forcing period: `K` near 0 regular, near 1 chaotic.
//! - [`period`]: the smallest period of section points within a tolerance relative to the
//!   attractor size, and the number of distinct points.
//! - [`rotation`]: the rotation number of a closed invariant curve on the section, in turns per
//!   iterate in `[0, 1)`, and the secondary frequency it implies.

pub mod autocorr;
pub mod classify;
pub mod comfort;
pub mod lines;
pub mod lyapunov;
pub mod period;
pub mod rotation;
pub mod spectrum;
pub mod zero_one;
