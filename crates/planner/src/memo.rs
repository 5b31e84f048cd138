//! `P⁻¹ a` of row gradients, kept across the active-set solves of one factorization of P.
//!
//! The certified active-set solve ([`crate::active`]) needs `P⁻¹ a` of every row and cone
//! part it meets. From one replan to the next P is most often the same matrix, bit for bit
//! (the reference solve then keeps its factor), and the rows' variable parts are the same
//! few hundred functions of the layout (the speed at a support point, a gap at one): only
//! their constants change. A direct-mapped table keyed by a row's variable part (its columns
//! and coefficients, bit for bit) keeps their solved vectors while the factorization stays
//! the same. A hit is the very vector a new solve would give (the same factor, the same
//! right-hand side, and the banded solves give the same bits one at a time or side by side),
//! so what the table holds changes no result, only how often P is solved.

use crate::grid::Lin;

/// Entries of the table (a power of two): a layout has a few hundred distinct rows.
const ENTRIES: usize = 1024;

/// A row's variable part, bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Key {
    len: usize,
    cols: [usize; 4],
    coefs: [u64; 4],
}

impl Key {
    fn of(lin: &Lin) -> Key {
        let mut key = Key {
            len: lin.len,
            cols: [0; 4],
            coefs: [0; 4],
        };
        key.cols[..lin.len].copy_from_slice(&lin.cols[..lin.len]);
        for (k, c) in key.coefs.iter_mut().zip(&lin.coefs[..lin.len]) {
            *k = c.to_bits();
        }
        key
    }

    /// Its entry in the table.
    fn entry(&self) -> usize {
        let mut h = self.len as u64;
        for (&c, &a) in self.cols.iter().zip(&self.coefs) {
            h = (h ^ c as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
            h = (h ^ a).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
        (h >> (64 - ENTRIES.trailing_zeros())) as usize
    }
}

/// The table: for each entry the key it holds and the factorization it was solved with, if
/// any, and `P⁻¹ a` of it (`nvar` values).
#[derive(Debug, Default)]
pub(crate) struct Memo {
    /// The factorization of the vectors wanted now, and the number of variables.
    factor: u64,
    nvar: usize,
    keys: Vec<Option<(u64, Key)>>,
    values: Vec<f64>,
}

impl Memo {
    /// From now on only the vectors of the factorization `factor` of `nvar` variables are
    /// found (the others are left in place, to be overwritten).
    pub fn keep_for(&mut self, factor: u64, nvar: usize) {
        self.factor = factor;
        if self.nvar != nvar || self.keys.is_empty() {
            self.nvar = nvar;
            self.keys.clear();
            self.keys.resize(ENTRIES, None);
            self.values.resize(ENTRIES * nvar, 0.0);
        }
    }

    /// `P⁻¹ a` of `lin`'s variable part, if the table holds it.
    pub fn get(&self, lin: &Lin) -> Option<&[f64]> {
        let key = Key::of(lin);
        let e = key.entry();
        (self.keys.get(e)? == &Some((self.factor, key)))
            .then(|| &self.values[e * self.nvar..(e + 1) * self.nvar])
    }

    /// Keeps `solved`, `P⁻¹ a` of `lin`'s variable part (in place of what its entry held).
    pub fn put(&mut self, lin: &Lin, solved: &[f64]) {
        let key = Key::of(lin);
        let e = key.entry();
        if e < self.keys.len() && solved.len() == self.nvar {
            self.keys[e] = Some((self.factor, key));
            self.values[e * self.nvar..(e + 1) * self.nvar].copy_from_slice(solved);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lin(cols: &[usize], coefs: &[f64], constant: f64) -> Lin {
        let mut l = Lin {
            len: cols.len(),
            cols: [0; 4],
            coefs: [0.0; 4],
            constant,
        };
        l.cols[..cols.len()].copy_from_slice(cols);
        l.coefs[..cols.len()].copy_from_slice(coefs);
        l
    }

    #[test]
    fn a_vector_is_found_by_the_variable_part_only_and_only_for_its_factorization() {
        let mut memo = Memo::default();
        memo.keep_for(1, 3);
        let a = lin(&[0, 2], &[1.0, -1.0], 5.0);
        assert_eq!(memo.get(&a), None);
        memo.put(&a, &[1.0, 2.0, 3.0]);
        // Another constant: the same variable part.
        assert_eq!(
            memo.get(&lin(&[0, 2], &[1.0, -1.0], -7.0)),
            Some(&[1.0, 2.0, 3.0][..])
        );
        // Another coefficient (even only its zero's sign), column or length: not found.
        assert_eq!(memo.get(&lin(&[0, 2], &[1.0, -1.0 + 1e-16], 5.0)), None);
        assert_eq!(memo.get(&lin(&[0, 1], &[1.0, -1.0], 5.0)), None);
        assert_eq!(memo.get(&lin(&[0], &[1.0], 5.0)), None);
        let zero = lin(&[1], &[0.0], 0.0);
        memo.put(&zero, &[4.0, 5.0, 6.0]);
        assert_eq!(memo.get(&lin(&[1], &[-0.0], 0.0)), None);
        assert_eq!(memo.get(&zero), Some(&[4.0, 5.0, 6.0][..]));
        // The same factorization keeps the table; another one hides what it holds.
        memo.keep_for(1, 3);
        assert!(memo.get(&a).is_some());
        memo.keep_for(2, 3);
        assert_eq!(memo.get(&a), None);
        memo.put(&a, &[7.0, 8.0, 9.0]);
        assert_eq!(memo.get(&a), Some(&[7.0, 8.0, 9.0][..]));
        memo.keep_for(1, 3);
        assert_eq!(
            memo.get(&a),
            None,
            "the entry holds factorization 2's vector now"
        );
        memo.keep_for(2, 4);
        assert_eq!(memo.get(&a), None);
    }
}
