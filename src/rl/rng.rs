//! Seeded random numbers. Every random draw of the RL core (env resets, action sampling, initial
//! weights, minibatch shuffles) comes from one of these, so that the same seed gives the same run.
//! candle's own CPU RNG cannot be seeded, which is why nothing here uses it.

use rand::SeedableRng;

/// The generator used everywhere: PCG-64, small, fast, and serialisable for checkpoints.
pub type EnvRng = rand_pcg::Pcg64;

/// A generator from a 64-bit seed.
pub fn seeded(seed: u64) -> EnvRng {
    EnvRng::seed_from_u64(seed)
}

/// A generator seeded from the operating system, for envs reset without a seed (as Gymnasium does).
pub fn from_entropy() -> EnvRng {
    EnvRng::from_os_rng()
}
