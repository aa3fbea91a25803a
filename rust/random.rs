//! Seeded random streams for the studies and the wind (SplitMix64, Steele, Lea and Flood,
//! OOPSLA 2014): stream `k` of seed `s` is a pure function of `(s, k)`, so result `k` of a
//! study never depends on how many others run, nor on the threads that run them.

/// SplitMix64: 64-bit state, one add and a mix per draw.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl SplitMix64 {
    /// Stream `stream` of `seed`: independent streams for independent parts of a study.
    pub fn new(seed: u64, stream: u64) -> Self {
        SplitMix64 {
            state: mix(seed ^ mix(stream.wrapping_add(1).wrapping_mul(GOLDEN))),
        }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN);
        mix(self.state)
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal deviate (Box-Muller, one of the pair: the stream stays a pure
    /// function of the draw count).
    pub fn normal(&mut self) -> f64 {
        // 1 - u is in (0, 1]: the logarithm is finite
        let r = (-2.0 * (1.0 - self.uniform()).ln()).sqrt();
        r * (std::f64::consts::TAU * self.uniform()).cos()
    }

    /// Fill `out` with standard normal deviates, two per Marsaglia polar draw (Marsaglia and
    /// Bray, SIAM Review 6, 1964: no trigonometry, which matters at a kilohertz per flight);
    /// for an odd length the last pair's second deviate is dropped. The number of uniforms
    /// consumed depends on the rejections, so the stream stays a pure function of the calls.
    #[inline]
    pub fn fill_normal(&mut self, out: &mut [f64]) {
        for pair in out.chunks_mut(2) {
            let (u, v, s) = loop {
                let u = 2.0 * self.uniform() - 1.0;
                let v = 2.0 * self.uniform() - 1.0;
                let s = u * u + v * v;
                // s = 0 has probability 2^-106 and would divide by zero
                if s < 1.0 && s > 0.0 {
                    break (u, v, s);
                }
            };
            let f = (-2.0 * s.ln() / s).sqrt();
            pair[0] = u * f;
            if let Some(second) = pair.get_mut(1) {
                *second = v * f;
            }
        }
    }

    /// Three standard normal deviates ([`SplitMix64::fill_normal`]).
    #[inline]
    pub fn normal3(&mut self) -> [f64; 3] {
        let mut z = [0.0; 3];
        self.fill_normal(&mut z);
        z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<u64> = (0..4).map(|_| SplitMix64::new(7, 3).next_u64()).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        let mut s = SplitMix64::new(7, 3);
        let mut t = SplitMix64::new(7, 4);
        assert_ne!(s.next_u64(), t.next_u64());
        let mean = (0..100_000).map(|_| s.uniform()).sum::<f64>() / 1e5;
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
        // normal deviates: mean 0, variance 1 (100k draws: standard errors 0.003 and 0.0045)
        let z: Vec<f64> = (0..100_000).map(|_| s.normal()).collect();
        let m = z.iter().sum::<f64>() / 1e5;
        let v = z.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 1e5;
        assert!(m.abs() < 0.015 && (v - 1.0).abs() < 0.025, "{m} {v}");
        // normal3 (polar pairs): each coordinate N(0, 1), the first two (one pair) uncorrelated
        let z: Vec<[f64; 3]> = (0..100_000).map(|_| s.normal3()).collect();
        for i in 0..3 {
            let m = z.iter().map(|x| x[i]).sum::<f64>() / 1e5;
            let v = z.iter().map(|x| (x[i] - m).powi(2)).sum::<f64>() / 1e5;
            assert!(m.abs() < 0.015 && (v - 1.0).abs() < 0.025, "{i}: {m} {v}");
        }
        let c = z.iter().map(|x| x[0] * x[1]).sum::<f64>() / 1e5;
        assert!(c.abs() < 0.015, "{c}");
    }
}
