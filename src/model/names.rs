//! Name resolution helpers: the file's one namespace (plates, modules,
//! imports) and "did you mean" suggestions for near misses.

/// The closest candidate to `name`, if it is close enough to be a typo: an
/// edit distance of at most a third of the name's length (at least 1), and
/// never the name itself. Ties go to the first candidate, so that the
/// suggestion is deterministic.
pub fn suggest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    let mut best: Option<(usize, &'a str)> = None;
    for c in candidates {
        if c == name {
            continue;
        }
        let d = strsim::damerau_levenshtein(name, c);
        // Replacing every character is not a typo: `a` does not suggest `m`.
        if d < name.chars().count().max(c.chars().count())
            && d <= limit
            && best.is_none_or(|(bd, _)| d < bd)
        {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

/// What a top-level name refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Symbol {
    /// An inline plate or an alias: index into `Model::plates`.
    Plate(usize),
    /// A named module: index into the sequence's modules, once built; here
    /// the index of its statement among the file's named modules.
    Module(usize),
    /// An import: index into `Model::imports`.
    Import(usize),
}

impl Symbol {
    /// "plate", "module" or "import", for messages.
    pub fn kind(self) -> &'static str {
        match self {
            Symbol::Plate(_) => "plate",
            Symbol::Module(_) => "module",
            Symbol::Import(_) => "import",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_near_misses_only() {
        let names = ["walls", "lid", "floor"];
        assert_eq!(suggest("wals", names), Some("walls"));
        assert_eq!(suggest("lld", names), Some("lid"));
        assert_eq!(suggest("roof", names), None);
        assert_eq!(suggest("walls", names), None);
        assert_eq!(suggest("a", ["m", "ab"]), Some("ab"));
        assert_eq!(suggest("x", ["m"]), None);
    }

    #[test]
    fn transpositions_count_once() {
        assert_eq!(suggest("fingre", ["finger", "tenon"]), Some("finger"));
    }
}
