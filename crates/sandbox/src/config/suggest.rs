//! "Did you mean" suggestions for misspelt keys.

/// Levenshtein distance between `a` and `b`, counted in characters.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0; b.len() + 1];
    for (i, ca) in a.chars().enumerate() {
        cur[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitution = prev[j] + usize::from(ca != cb);
            cur[j + 1] = substitution.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The candidate closest to `word`, if it is close enough to be a plausible typo: at most
/// 2 edits, and at most a third of the word's length (so `x` never suggests `y`). Among equally
/// close candidates one that is a prefix of the word or has it as prefix wins (`k_dd` → `k_d`
/// rather than `k_dv`), then the earlier one, which keeps suggestions deterministic.
pub fn did_you_mean<'a, I>(word: &str, candidates: I) -> Option<&'a str>
where
    I: IntoIterator<Item = &'a str>,
{
    let limit = (word.chars().count() / 3).min(2);
    let mut best: Option<(usize, &'a str)> = None;
    for c in candidates {
        // A case-only difference is the most plausible typo of all.
        let d = if c.eq_ignore_ascii_case(word) { 0 } else { edit_distance(word, c) };
        let unrelated = usize::from(!(word.starts_with(c) || c.starts_with(word)));
        let rank = 2 * d + unrelated;
        if d <= limit && best.is_none_or(|(br, _)| rank < br) {
            best = Some((rank, c));
        }
    }
    best.map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        assert_eq!(edit_distance("", ""), 0);
        assert_eq!(edit_distance("k_pv", "k_pv"), 0);
        assert_eq!(edit_distance("k_pvv", "k_pv"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("ä", "a"), 1, "characters, not bytes");
    }

    #[test]
    fn suggestions() {
        let gains = ["k_pv", "k_dv", "k_domega", "k_d", "right_hand", "left_hand", "pinv_rtol"];
        assert_eq!(did_you_mean("k_pvv", gains), Some("k_pv"));
        assert_eq!(did_you_mean("k_dd", gains), Some("k_d"), "prefix wins the tie with k_dv");
        assert_eq!(did_you_mean("k_pd", gains), Some("k_pv"), "plain tie: the earlier one");
        assert_eq!(did_you_mean("k_domgea", gains), Some("k_domega"));
        assert_eq!(did_you_mean("righthand", gains), Some("right_hand"));
        assert_eq!(did_you_mean("Pinv_Rtol", gains), Some("pinv_rtol"));
        assert_eq!(did_you_mean("stiffness", gains), None);
        let sections = ["robot", "controller", "task", "wall", "simulation", "output", "render"];
        assert_eq!(did_you_mean("controler", sections), Some("controller"));
        assert_eq!(did_you_mean("x", ["y", "z"]), None, "one letter is too short to guess");
    }
}
