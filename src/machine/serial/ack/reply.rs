//! The `ack` protocol: the host sends one line and waits for one reply. `ok` accepts the line;
//! a reply starting with `error` (any case) or `!!` rejects it. Used by simple benders whose
//! firmware has no receive buffer to speak of.

/// A line an `ack` machine sends.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Reply {
    /// The line was done.
    Ok,
    /// The line was refused, with the machine's text.
    Error(String),
    /// Anything else (informational).
    Other(String),
}

/// Classify one received line.
pub fn parse_reply(line: &str) -> Reply {
    let t = line.trim();
    if t.eq_ignore_ascii_case("ok") || t.starts_with("ok ") {
        Reply::Ok
    } else if t.to_ascii_lowercase().starts_with("error") || t.starts_with("!!") {
        Reply::Error(t.to_string())
    } else {
        Reply::Other(t.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replies_are_classified() {
        assert_eq!(parse_reply("ok\r"), Reply::Ok);
        assert_eq!(parse_reply("OK"), Reply::Ok);
        assert!(matches!(
            parse_reply("error: bend over limit"),
            Reply::Error(_)
        ));
        assert!(matches!(parse_reply("!! jam"), Reply::Error(_)));
        assert!(matches!(parse_reply("hello"), Reply::Other(_)));
    }
}
