//! Spelling: the known words nearest a written one, by optimal-string-alignment edit distance
//! within a budget that grows with the word's length. The parser's "did you mean" (relations,
//! shapes, verbs) and grounding's (colours, nouns, ids of the scene) both ask it, so a misspelt
//! object gets the same help as a misspelt relation.

/// How many edits a written word of `n_chars` characters may be from a known one; `None` below
/// three characters, too short to judge.
pub(crate) fn typo_budget(n_chars: usize) -> Option<usize> {
    match n_chars {
        0..=2 => None,
        3..=4 => Some(1),
        5..=8 => Some(2),
        _ => Some(3),
    }
}

/// The `known` words within the budget of `written`, nearest first (ties: the shorter first),
/// each once; none when `written` is itself known.
pub(crate) fn nearest<'a>(written: &str, known: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let Some(budget) = typo_budget(written.chars().count()) else {
        return Vec::new();
    };
    let mut scored: Vec<(usize, &str)> = Vec::new();
    for word in known {
        if word == written {
            return Vec::new();
        }
        let d = edit_distance(written, word);
        if d <= budget && !scored.iter().any(|(_, w)| *w == word) {
            scored.push((d, word));
        }
    }
    scored.sort_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.len().cmp(&b.1.len())));
    scored.into_iter().map(|(_, w)| w.to_string()).collect()
}

/// Optimal-string-alignment distance: insertions, deletions, substitutions and swaps of
/// neighbouring characters each cost one.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut rows = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in rows.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in rows[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut d = (rows[i - 1][j] + 1)
                .min(rows[i][j - 1] + 1)
                .min(rows[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d = d.min(rows[i - 2][j - 2] + 1);
            }
            rows[i][j] = d;
        }
    }
    rows[a.len()][b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_words_within_the_budget_nearest_first() {
        assert_eq!(nearest("cueb", ["cube", "bowl", "cubes"]), vec!["cube"]);
        assert_eq!(nearest("rde", ["red", "green"]), vec!["red"]);
        assert_eq!(
            nearest("cylnder", ["cylinder", "cylinders", "cube"]),
            vec!["cylinder", "cylinders"]
        );
        assert!(
            nearest("cube", ["cube", "cubes"]).is_empty(),
            "a known word is not misspelt"
        );
        assert!(nearest("zq", ["zo"]).is_empty(), "two letters are too short to judge");
        assert!(nearest("zorgle", ["cube", "bowl"]).is_empty());
        assert_eq!(edit_distance("lfet", "left"), 1);
    }
}
