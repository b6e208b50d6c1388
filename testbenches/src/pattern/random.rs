//! POV-Ray 3.7's pattern random table (`PatternRands`): 32768 doubles in [0, 1) from a
//! default-seeded Mersenne Twister (MT19937, seed 5489), each draw divided by 2^32 as Boost's
//! `uniform_real` does. Cells and crackle index it with the noise hash.

use std::sync::OnceLock;

/// Length of the table.
const COUNT: usize = 32768;

/// MT19937 (Matsumoto and Nishimura), 32-bit output.
struct Mt19937 {
    state: [u32; 624],
    index: usize,
}

impl Mt19937 {
    fn new(seed: u32) -> Self {
        let mut state = [0u32; 624];
        state[0] = seed;
        for i in 1..624 {
            let prev = state[i - 1];
            state[i] = 1_812_433_253u32
                .wrapping_mul(prev ^ (prev >> 30))
                .wrapping_add(i as u32);
        }
        Mt19937 { state, index: 624 }
    }

    fn twist(&mut self) {
        for i in 0..624 {
            let y = (self.state[i] & 0x8000_0000) | (self.state[(i + 1) % 624] & 0x7FFF_FFFF);
            let mut v = self.state[(i + 397) % 624] ^ (y >> 1);
            if y & 1 != 0 {
                v ^= 0x9908_B0DF;
            }
            self.state[i] = v;
        }
        self.index = 0;
    }

    fn next_u32(&mut self) -> u32 {
        if self.index >= 624 {
            self.twist();
        }
        let mut y = self.state[self.index];
        self.index += 1;
        y ^= y >> 11;
        y ^= (y << 7) & 0x9D2C_5680;
        y ^= (y << 15) & 0xEFC6_0000;
        y ^= y >> 18;
        y
    }
}

fn table() -> &'static [f64] {
    static TABLE: OnceLock<Vec<f64>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut mt = Mt19937::new(5489);
        let mut v = Vec::with_capacity(COUNT);
        while v.len() < COUNT {
            let r = mt.next_u32() as f64 / 4_294_967_296.0;
            if r < 1.0 {
                v.push(r);
            }
        }
        v
    })
}

/// Entry `seed` (modulo the table length) of the pattern random table.
pub(crate) fn pattern_rand(seed: usize) -> f64 {
    table()[seed % COUNT]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mersenne_twister_reference_output() {
        // The 10000th output of MT19937 seeded with 5489 is 4123659995 (C++ [rand.predef]).
        let mut mt = Mt19937::new(5489);
        for _ in 0..9999 {
            mt.next_u32();
        }
        assert_eq!(mt.next_u32(), 4_123_659_995);
    }

    #[test]
    fn table_values_in_unit_interval() {
        let first = Mt19937::new(5489).next_u32() as f64 / 4_294_967_296.0;
        assert_eq!(pattern_rand(0), first);
        assert_eq!(pattern_rand(COUNT + 5), pattern_rand(5));
        assert!((0..COUNT).all(|i| (0.0..1.0).contains(&pattern_rand(i))));
    }
}
