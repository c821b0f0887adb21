//! A map that refinement fills pass by pass: what earlier passes stored
//! lies in a sorted vector of exactly its size, what this pass adds in a
//! hash table until [`Settled::settle`] merges it in. A hash table holds an
//! entry in about 1.5 of its slots (it grows by doubling) and the vector in
//! one; lookups in the vector are binary searches.

use std::hash::Hash;

use rustc_hash::FxHashMap as HashMap;

#[derive(Debug, Clone)]
pub(super) struct Settled<K, V> {
    settled: Vec<(K, V)>,
    fresh: HashMap<K, V>,
}

impl<K, V> Default for Settled<K, V> {
    fn default() -> Self {
        Settled {
            settled: Vec::new(),
            fresh: HashMap::default(),
        }
    }
}

impl<K: Copy + Ord + Hash, V> Settled<K, V> {
    fn position(&self, key: &K) -> Result<usize, usize> {
        self.settled.binary_search_by(|(k, _)| k.cmp(key))
    }

    pub(super) fn get(&self, key: &K) -> Option<&V> {
        match self.position(key) {
            Ok(i) => Some(&self.settled[i].1),
            Err(_) => self.fresh.get(key),
        }
    }

    pub(super) fn contains_key(&self, key: &K) -> bool {
        self.get(key).is_some()
    }

    /// The value of `key`, inserted as `V::default()` if absent.
    pub(super) fn get_or_default(&mut self, key: K) -> &mut V
    where
        V: Default,
    {
        match self.position(&key) {
            Ok(i) => &mut self.settled[i].1,
            Err(_) => self.fresh.entry(key).or_default(),
        }
    }

    pub(super) fn insert(&mut self, key: K, value: V) {
        match self.position(&key) {
            Ok(i) => self.settled[i].1 = value,
            Err(_) => {
                self.fresh.insert(key, value);
            }
        }
    }

    /// Every entry, the settled ones first (in key order), then this
    /// pass's (in no order).
    pub(super) fn iter(&self) -> impl Iterator<Item = (&K, &V)> {
        self.settled
            .iter()
            .map(|(k, v)| (k, v))
            .chain(self.fresh.iter())
    }

    /// Bytes held, by capacity (a profiling aid, WAVRAD_TRACE).
    pub(super) fn bytes(&self) -> usize {
        self.settled.capacity() * std::mem::size_of::<(K, V)>()
            + super::project::table_bytes(&self.fresh)
    }

    /// Merges this pass's entries into the sorted vector.
    pub(super) fn settle(&mut self) {
        if self.fresh.is_empty() {
            return;
        }
        let mut fresh: Vec<(K, V)> = std::mem::take(&mut self.fresh).into_iter().collect();
        fresh.sort_unstable_by_key(|&(k, _)| k);
        let old = std::mem::take(&mut self.settled);
        let mut merged = Vec::with_capacity(old.len() + fresh.len());
        let (mut a, mut b) = (old.into_iter().peekable(), fresh.into_iter().peekable());
        loop {
            let take_a = match (a.peek(), b.peek()) {
                (Some(x), Some(y)) => x.0 < y.0,
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (None, None) => break,
            };
            merged.extend(if take_a { a.next() } else { b.next() });
        }
        self.settled = merged;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_survive_settling_and_updates_find_them() {
        let mut m: Settled<u32, i32> = Settled::default();
        for k in [5, 1, 9] {
            m.insert(k, k as i32);
        }
        m.settle();
        m.insert(3, 30);
        m.insert(9, 90); // an update of a settled entry
        *m.get_or_default(4) += 4;
        *m.get_or_default(1) += 100;
        assert_eq!(m.iter().count(), 5);
        m.settle();
        let all: Vec<(u32, i32)> = m.iter().map(|(&k, &v)| (k, v)).collect();
        assert_eq!(all, vec![(1, 101), (3, 30), (4, 4), (5, 5), (9, 90)]);
        assert!(m.contains_key(&4) && !m.contains_key(&2));
        assert_eq!(m.get(&7), None);
    }
}
