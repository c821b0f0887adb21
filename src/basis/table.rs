//! The named bases: one table from which every name list is drawn (the
//! figure order [`BASIS_NAMES`], the accepted aliases, the help string and
//! the unknown-name error), so that a basis added here appears everywhere.

/// The two families of §7.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Family {
    /// M_M: smooth functions are the orthonormal Legendre polynomials of degree < M.
    Multiwavelet,
    /// F_M: smooth functions are M adjacent boxes of equal width.
    Flatlet,
}

/// One named basis: its name, the other names it answers to, its family and M.
#[derive(Debug, Clone, Copy)]
pub(super) struct Entry {
    pub name: &'static str,
    pub aliases: &'static [&'static str],
    pub family: Family,
    pub m: usize,
}

const fn entry(name: &'static str, family: Family, m: usize) -> Entry {
    Entry {
        name,
        aliases: &[],
        family,
        m,
    }
}

/// Every named basis, in the order figures list them.
const TABLE: [Entry; 7] = [
    Entry {
        name: "haar",
        aliases: &["m1", "f1"],
        family: Family::Multiwavelet,
        m: 1,
    },
    entry("m2", Family::Multiwavelet, 2),
    entry("m3", Family::Multiwavelet, 3),
    entry("m4", Family::Multiwavelet, 4),
    entry("m5", Family::Multiwavelet, 5),
    entry("f2", Family::Flatlet, 2),
    entry("f3", Family::Flatlet, 3),
];

/// The bases with a name on every interface, in the order figures list them.
pub const BASIS_NAMES: [&str; TABLE.len()] = {
    let mut names = [""; TABLE.len()];
    let mut i = 0;
    while i < TABLE.len() {
        names[i] = TABLE[i].name;
        i += 1;
    }
    names
};

/// The largest M in the table.
pub(super) const TABLE_MAX_M: usize = {
    let mut m = 0;
    let mut i = 0;
    while i < TABLE.len() {
        if TABLE[i].m > m {
            m = TABLE[i].m;
        }
        i += 1;
    }
    m
};

/// The entry called `name` or one of its aliases (any case).
pub(super) fn lookup(name: &str) -> Option<&'static Entry> {
    let name = name.to_ascii_lowercase();
    TABLE
        .iter()
        .find(|e| e.name == name || e.aliases.contains(&name.as_str()))
}

/// The accepted names for help texts and errors:
/// `haar (= m1 = f1), m2, m3, m4, m5, f2, f3`.
pub fn names_help() -> String {
    TABLE
        .iter()
        .map(|e| {
            if e.aliases.is_empty() {
                e.name.to_string()
            } else {
                format!("{} (= {})", e.name, e.aliases.join(" = "))
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// An unknown basis name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown basis `{name}` (expected one of: {})", names_help())]
pub struct UnknownBasis {
    pub name: String,
}
