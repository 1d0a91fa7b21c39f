//! Errors said as a person would, for the page: an error reply's `human` field. The machine form
//! stays beside it (`kind`, `message` as `srem --json` prints it, `span`, `suggestions`), so tests
//! and scripts keep reading the fields they read; only the page shows these words.
//!
//! Each wording comes from the error's own fields (a limit's name and numbers, a setting's range,
//! a parse error's message without its byte span), never from parsing its text.

use std::fmt;

/// A sampler setting outside what the server will run: `settings.steps: 3000 is not in 1..=2000`.
#[derive(Debug, Clone, PartialEq)]
pub struct SettingOutOfRange {
    /// The field's name in `settings` (`steps`).
    pub field: &'static str,
    /// What the page's settings panel calls it (`Steps`).
    pub label: &'static str,
    /// The value asked for.
    pub value: f64,
    /// The smallest value allowed (or, when `min_excluded`, the bound it must be above).
    pub min: f64,
    /// Whether `min` itself is refused (a step size must be above 0).
    pub min_excluded: bool,
    /// The largest value allowed.
    pub max: f64,
    /// Whether the setting counts (steps, chains): its range is written `1..=2000`.
    pub whole: bool,
}

impl SettingOutOfRange {
    /// The range as the machine form writes it: `1..=2000` for whole numbers, `[0, 0.2]`, `(0, 0.5]`.
    fn range(&self) -> String {
        if self.whole {
            format!("{}..={}", self.min, self.max)
        } else {
            format!(
                "{}{}, {}]",
                if self.min_excluded { '(' } else { '[' },
                self.min,
                self.max
            )
        }
    }

    /// The same, said as a person would: "Steps can be at most 2000 (you asked for 3000)".
    pub fn human(&self) -> String {
        let (label, value) = (self.label, self.value);
        if value.is_nan() {
            format!("{label} must be a number from {} to {}", self.min, self.max)
        } else if value > self.max {
            format!("{label} can be at most {} (you asked for {value})", self.max)
        } else if self.min_excluded {
            format!("{label} must be more than {} (you asked for {value})", self.min)
        } else {
            format!("{label} must be at least {} (you asked for {value})", self.min)
        }
    }
}

impl fmt::Display for SettingOutOfRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "settings.{}: {} is not in {}", self.field, self.value, self.range())
    }
}

impl std::error::Error for SettingOutOfRange {}

/// What `limit` (a constant's name) counts, said as a person would, with `value` asked and the
/// `limit` allowed; `what` is the machine form's own description, for limits not named here.
fn limit_words(name: &str, what: &str, value: usize, limit: usize) -> String {
    match name {
        "MAX_TERMS" => format!("This instruction makes {value} terms; the most a plan can have is {limit}"),
        "MAX_MOVABLE_OBJECTS" => {
            format!("This plan would move {value} objects; one plan can move at most {limit}")
        }
        "MAX_SCENE_OBJECTS" => format!("The scene has {value} objects; a scene can have at most {limit}"),
        "MAX_SHAPE_MEMBERS" => format!("A shape here has {value} members; a shape can have at most {limit}"),
        "MAX_RELATION_PAIRS" => format!(
            "A relation here pairs {value} subjects with references; one relation can have at most {limit} pairs"
        ),
        "MAX_TRAJECTORY_VALUES" => format!(
            "This plan would keep {value} numbers of its trajectory, more than the {limit} a plan may \
             keep: use fewer steps or chains"
        ),
        "MAX_TRAIN_STEPS" => format!("Training can take at most {limit} steps (you asked for {value})"),
        _ => format!("{what}: {value}, more than the {limit} allowed"),
    }
}

/// The first letter in upper case.
fn sentence(text: &str) -> String {
    let mut chars = text.chars();
    match chars.next() {
        Some(first) => first.to_uppercase().chain(chars).collect(),
        None => String::new(),
    }
}

/// A core error, said as a person would: a parse error without its byte span (the page
/// underlines it), a limit by what it counts. `None` where the message already reads so.
pub fn core_human(err: &srem_plan::Error) -> Option<String> {
    match err {
        srem_plan::Error::Parse { message, .. } => Some(sentence(message)),
        srem_plan::Error::Limit {
            what,
            value,
            limit,
            name,
        } => Some(limit_words(name, what, *value, *limit)),
        _ => None,
    }
}

/// Any error the server answers with, said as a person would, when it has words of its own.
pub fn human(err: &anyhow::Error) -> Option<String> {
    err.chain().find_map(|e| {
        if let Some(setting) = e.downcast_ref::<SettingOutOfRange>() {
            Some(setting.human())
        } else {
            e.downcast_ref::<srem_plan::Error>().and_then(core_human)
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setting(
        field: &'static str,
        label: &'static str,
        value: f64,
        min: f64,
        min_excluded: bool,
        max: f64,
    ) -> SettingOutOfRange {
        SettingOutOfRange {
            field,
            label,
            value,
            min,
            min_excluded,
            max,
            whole: field == "steps" || field == "chains",
        }
    }

    #[test]
    fn a_setting_keeps_its_machine_form_and_is_said_in_words() {
        let steps = setting("steps", "Steps", 3000.0, 1.0, false, 2000.0);
        assert_eq!(steps.to_string(), "settings.steps: 3000 is not in 1..=2000");
        assert_eq!(steps.human(), "Steps can be at most 2000 (you asked for 3000)");
        let chains = setting("chains", "Chains", 0.0, 1.0, false, 64.0);
        assert_eq!(chains.to_string(), "settings.chains: 0 is not in 1..=64");
        assert_eq!(chains.human(), "Chains must be at least 1 (you asked for 0)");
        let noise = setting("noise", "Noise", 0.5, 0.0, false, 0.2);
        assert_eq!(noise.to_string(), "settings.noise: 0.5 is not in [0, 0.2]");
        let step = setting("step_size", "Step size", 0.0, 0.0, true, 0.5);
        assert_eq!(step.to_string(), "settings.step_size: 0 is not in (0, 0.5]");
        assert_eq!(step.human(), "Step size must be more than 0 (you asked for 0)");
        assert_eq!(
            setting("noise", "Noise", f64::NAN, 0.0, false, 0.2).human(),
            "Noise must be a number from 0 to 0.2"
        );
    }

    #[test]
    fn limits_are_said_by_what_they_count() {
        let err = anyhow::Error::from(srem_plan::Error::Limit {
            what: "terms of the goal".into(),
            value: 70,
            limit: 64,
            name: "MAX_TERMS",
        })
        .context("the plan is too large");
        assert_eq!(
            human(&err).as_deref(),
            Some("This instruction makes 70 terms; the most a plan can have is 64")
        );
        assert_eq!(
            format!("{err:#}"),
            "the plan is too large: terms of the goal: 70 is over the limit of 64 (MAX_TERMS)",
            "the machine form stays as it was"
        );
        assert_eq!(
            limit_words("MAX_SOMETHING_NEW", "widgets", 9, 8),
            "widgets: 9, more than the 8 allowed"
        );
    }

    #[test]
    fn a_parse_error_is_said_without_its_bytes() {
        let err = srem_plan::Error::Parse {
            span: srem_plan::Span { start: 17, end: 23 },
            message: "unknown word \"zorgle\" after \"the red cube\": expected a relation".into(),
            suggestions: Vec::new(),
        };
        assert!(err.to_string().contains("at bytes 17..23"));
        assert_eq!(
            core_human(&err).as_deref(),
            Some("Unknown word \"zorgle\" after \"the red cube\": expected a relation")
        );
        assert_eq!(human(&anyhow::anyhow!("plain")), None);
    }
}
