//! Text for messages: what a user wrote, quoted back at a bounded length
//! (a 100 MB number in a file must not become a 100 MB error).

/// The first `max` characters of `text`, with `...` if it is longer.
pub fn shorten(text: &str, max: usize) -> String {
    match text.char_indices().nth(max) {
        Some((at, _)) => format!("{}...", &text[..at]),
        None => text.to_string(),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn long_text_is_cut_at_a_character() {
        assert_eq!(super::shorten("abc", 3), "abc");
        assert_eq!(super::shorten("abcd", 3), "abc...");
        assert_eq!(super::shorten("ééé", 2), "éé...");
    }
}
