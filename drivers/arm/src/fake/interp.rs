//! The fake controller's URScript reader: exactly the subset the generator writes (a `def … end`
//! program of register writes, `set_tcp`, `set_payload`, `movel(p[…], a=…, v=…, r=0)`, digital
//! outputs, `sleep`, `halt` and `if not get_…_digital_in(n): … end`). Anything else is a syntax
//! error, and a program with one never runs, as on a real controller.

use crate::error::{ArmError, Context as _, Result};

/// One statement.
#[derive(Debug, Clone, PartialEq)]
pub enum Statement {
    /// `write_output_integer_register(register, value)`.
    WriteRegister(u8, i32),
    /// `set_tcp(p[…])`.
    SetTcp([f64; 6]),
    /// `set_payload(mass, [cog])`.
    SetPayload(f64, [f64; 3]),
    /// `movel(p[…], a=…, v=…, r=0)`.
    MoveL {
        /// Target pose in the base frame.
        pose: [f64; 6],
        /// Acceleration, m/s².
        accel_m_s2: f64,
        /// Speed, m/s.
        speed_m_s: f64,
    },
    /// `set_standard_digital_out(pin, b)` (`tool` false) or `set_tool_digital_out` (`tool` true).
    SetOutput {
        /// Tool bank.
        tool: bool,
        /// Pin.
        pin: u8,
        /// Level.
        on: bool,
    },
    /// `sleep(s)`.
    Sleep(f64),
    /// `halt`.
    Halt,
    /// `if not get_…_digital_in(pin): body end`.
    IfNotInput {
        /// Tool bank.
        tool: bool,
        /// Pin.
        pin: u8,
        /// Run when the input is low.
        body: Vec<Statement>,
    },
}

/// A parsed program.
#[derive(Debug, Clone, PartialEq)]
pub struct ScriptProgram {
    /// The name after `def`.
    pub name: String,
    /// Its statements.
    pub body: Vec<Statement>,
}

/// Parses a whole program; any line outside the subset is an error naming it.
pub fn parse_program(text: &str) -> Result<ScriptProgram> {
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty())
        .collect();
    let Some(&(n, first)) = lines.first() else {
        return Err(script("syntax error: empty program"));
    };
    let name = first
        .strip_prefix("def ")
        .and_then(|r| r.strip_suffix("():"))
        .filter(|n| !n.is_empty() && n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
        .ok_or_else(|| script(format!("syntax error on line {n}: expected `def name():`")))?;
    let mut at = 1;
    let body = parse_block(&lines, &mut at)?;
    if at != lines.len() {
        return Err(script(format!(
            "syntax error on line {}: text after the program's `end`",
            lines[at].0
        )));
    }
    Ok(ScriptProgram {
        name: name.to_string(),
        body,
    })
}

fn parse_block(lines: &[(usize, &str)], at: &mut usize) -> Result<Vec<Statement>> {
    let mut out = Vec::new();
    while let Some(&(n, line)) = lines.get(*at) {
        *at += 1;
        if line == "end" {
            return Ok(out);
        }
        let what = || format!("syntax error on line {n}: {line:?}");
        if line == "halt" {
            out.push(Statement::Halt);
            continue;
        }
        if let Some(cond) = line.strip_prefix("if not ").and_then(|r| r.strip_suffix(':')) {
            let (name, args) = call(cond).with_context(what)?;
            let tool = match name {
                "get_standard_digital_in" => false,
                "get_tool_digital_in" => true,
                _ => return Err(script(what())),
            };
            let [pin] = args.as_slice() else {
                return Err(script(what()));
            };
            let body = parse_block(lines, at)?;
            if body
                .iter()
                .any(|s| !matches!(s, Statement::WriteRegister(..) | Statement::Halt))
            {
                return Err(script(format!(
                    "syntax error in the `if` from line {n}: only register writes and halt may be guarded"
                )));
            }
            out.push(Statement::IfNotInput {
                tool,
                pin: whole(pin).with_context(what)?,
                body,
            });
            continue;
        }
        out.push(statement(line).with_context(what)?);
    }
    Err(script("syntax error: missing `end`"))
}

/// The interpreter's refusal.
fn script(problem: impl Into<String>) -> ArmError {
    ArmError::Script {
        problem: problem.into(),
    }
}

/// A whole number (a register, a value, a pin).
fn whole<T: std::str::FromStr>(s: &str) -> Result<T> {
    s.parse().map_err(|_| script(format!("{s:?} is not a whole number")))
}

/// `name(args)` split at top-level commas.
fn call(text: &str) -> Result<(&str, Vec<&str>)> {
    let open = text.find('(').ok_or_else(|| script("no call"))?;
    let inner = text[open + 1..]
        .strip_suffix(')')
        .ok_or_else(|| script("no closing parenthesis"))?;
    let mut args = Vec::new();
    let (mut depth, mut start) = (0i32, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '[' | '(' => depth += 1,
            ']' | ')' => depth -= 1,
            ',' if depth == 0 => {
                args.push(inner[start..i].trim());
                start = i + 1;
            }
            _ => {}
        }
    }
    if !inner.trim().is_empty() {
        args.push(inner[start..].trim());
    }
    Ok((&text[..open], args))
}

fn number(s: &str) -> Result<f64> {
    let v: f64 = s.parse().map_err(|_| script(format!("{s:?} is not a number")))?;
    if !v.is_finite() {
        return Err(script(format!("{s:?} is not finite")));
    }
    Ok(v)
}

fn list<const N: usize>(s: &str, prefix: &str) -> Result<[f64; N]> {
    let inner = s
        .strip_prefix(prefix)
        .and_then(|r| r.strip_suffix(']'))
        .ok_or_else(|| script(format!("{s:?} is not a {prefix}…] list")))?;
    let values: Vec<f64> = inner.split(',').map(|v| number(v.trim())).collect::<Result<_>>()?;
    values
        .try_into()
        .map_err(|v: Vec<f64>| script(format!("{} values, expected {N}", v.len())))
}

fn boolean(s: &str) -> Result<bool> {
    match s {
        "True" => Ok(true),
        "False" => Ok(false),
        _ => Err(script(format!("{s:?} is not True or False"))),
    }
}

fn statement(line: &str) -> Result<Statement> {
    let (name, args) = call(line)?;
    Ok(match (name, args.as_slice()) {
        ("write_output_integer_register", [r, v]) => Statement::WriteRegister(whole(r)?, whole(v)?),
        ("set_tcp", [p]) => Statement::SetTcp(list::<6>(p, "p[")?),
        ("set_payload", [m, cog]) => Statement::SetPayload(number(m)?, list::<3>(cog, "[")?),
        ("movel", [p, a, v, r]) => {
            let a = a.strip_prefix("a=").ok_or_else(|| script("movel: a= expected"))?;
            let v = v.strip_prefix("v=").ok_or_else(|| script("movel: v= expected"))?;
            if *r != "r=0" {
                return Err(script("movel: only r=0 (stop at every waypoint)"));
            }
            Statement::MoveL {
                pose: list::<6>(p, "p[")?,
                accel_m_s2: number(a)?,
                speed_m_s: number(v)?,
            }
        }
        ("set_standard_digital_out", [pin, b]) => Statement::SetOutput {
            tool: false,
            pin: whole(pin)?,
            on: boolean(b)?,
        },
        ("set_tool_digital_out", [pin, b]) => Statement::SetOutput {
            tool: true,
            pin: whole(pin)?,
            on: boolean(b)?,
        },
        ("sleep", [s]) => Statement::Sleep(number(s)?),
        _ => return Err(script("not in the supported subset")),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_subset_parses_and_anything_else_is_a_syntax_error() {
        let ok = "def p():\n  write_output_integer_register(25, 7)\n  movel(p[0.5, 0, 0.2, 3.14, 0, 0], a=1.2, v=0.25, r=0)  # x\n  if not get_standard_digital_in(1):\n    halt\n  end\nend\n";
        let p = parse_program(ok).expect("parses");
        assert_eq!(p.body.len(), 3);
        for bad in [
            "def p():\n  movej([0, 0, 0, 0, 0, 0])\nend\n",
            "def p():\n  movel(p[0.5, 0, 0.2, 3.14, 0, 0], a=1.2, v=0.25, r=0.05)\nend\n",
            "def p():\n  popup(\"hi\")\nend\n",
            "def p():\n  sleep(1)\n",
            "sec p():\n  sleep(1)\nend\n",
            "def p():\n  sleep(1)\nend\nmovel(p[0,0,0,0,0,0], a=1, v=1, r=0)\n",
        ] {
            assert!(parse_program(bad).is_err(), "{bad}");
        }
    }
}
