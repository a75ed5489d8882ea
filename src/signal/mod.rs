//! Signal processing for recorded and simulated ground motion: FFT and
//! Fourier amplitude spectra, response spectra, Konno-Ohmachi smoothing,
//! spectral ratios (transfer functions), zero-phase Butterworth filtering and
//! baseline correction. Standard library only; SI units throughout (s, Hz,
//! m, m/s, m/s^2).

pub mod baseline;
pub mod fft;
pub mod filter;
pub mod smoothing;
pub mod spectra;
pub mod transfer;

#[cfg(test)]
mod test_noise;
