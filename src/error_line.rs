//! One readable line for an error and its chain of causes.

/// The error's message followed by each cause that it does not already state: many errors
/// format their source into their own message and also return it from `source()`, which a
/// plain join of the chain would print twice ("X: Y: X: Y").
pub fn error_line(error: &(dyn std::error::Error + 'static)) -> String {
    let mut line = error.to_string();
    let mut cause = error.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
        cause = c.source();
    }
    line
}

#[cfg(test)]
mod tests {
    use super::error_line;

    #[derive(Debug, thiserror::Error)]
    #[error("inner reason")]
    struct Inner;

    #[derive(Debug, thiserror::Error)]
    #[error("at t = 0 s: {source}")]
    struct Repeats {
        source: Inner,
    }

    #[derive(Debug, thiserror::Error)]
    #[error("opening the file")]
    struct Wraps {
        #[source]
        source: Inner,
    }

    #[test]
    fn each_cause_is_said_once() {
        assert_eq!(
            error_line(&Repeats { source: Inner }),
            "at t = 0 s: inner reason"
        );
        assert_eq!(
            error_line(&Wraps { source: Inner }),
            "opening the file: inner reason"
        );
        let e = anyhow::Error::new(Repeats { source: Inner }).context("simulate");
        assert_eq!(error_line(e.as_ref()), "simulate: at t = 0 s: inner reason");
    }
}
