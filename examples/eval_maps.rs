//! Cross-check entry point: evaluates the generated flat maps on JSON Lines requests.
//!
//! ```text
//! echo '{"function":"flat_to_state","jet":[0,0,0,0,0, 0,0,0,0,0, 1,0,0,0,0, 0,0,0],"params":[0.5,9.81,0.0015,0.0015,0.0028]}' \
//!   | cargo run --release --example eval_maps
//! ```
//!
//! Each input line is an object with `function` (a name of [`Map`]: `flat_to_state`,
//! `flat_to_input`, `state_to_flat`, `linearizing_law`) and that function's inputs by name
//! (`quadflat::maps`); each output line is an object with the outputs by name, floats written so
//! that they parse back to the same double. Blank lines are skipped.
//!
//! A line that cannot be evaluated gets `{"error": "..."}` instead, and the next line is still
//! read: bytes that are not UTF-8, a line longer than [`MAX_LINE`] bytes, malformed JSON, a
//! duplicate key, an unknown function, a missing, extra, mistyped or wrong-length input, a
//! non-finite input, an input outside the maps' documented domain ([`quadflat::domain::check`],
//! the same check as the Python binding's: m, g, Ixx, Iyy, Izz > 0; thrust ξ > 0 and |φ|, |θ| <
//! 90° for `state_to_flat`; a reference acceleration with z̈ + g > 0 for the maps of the jet and
//! of z; for the `drag_*` maps d_xy, d_z ≥ 0, z̈ + g + d_xy ż > 0 and a positive drag-model
//! thrust), or a non-finite output. Text
//! from the request quoted in an error is cut to [`MAX_ECHO`] characters.
//!
//! Exit status 0 at the end of input, 1 if stdin cannot be read or stdout cannot be written
//! (closed pipe, full device): then one line on stderr, if stderr can take it, and no panic.

use std::fmt;
use std::io::{BufRead, Write};
use std::process::ExitCode;

use quadflat::maps::{Map, Port};
use serde::de::{Deserializer, MapAccess, Visitor};
use serde_json::Value;

/// Longest request line, in bytes (without its newline): a request is about 1 KiB.
const MAX_LINE: usize = 64 * 1024;
/// Longest piece of the request quoted back in an error, in characters.
const MAX_ECHO: usize = 64;

fn main() -> ExitCode {
    match serve(std::io::stdin().lock(), std::io::stdout().lock()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            // stderr may be closed too: nothing left to tell, but no panic either.
            let _ = writeln!(std::io::stderr(), "eval_maps: {error}");
            ExitCode::FAILURE
        }
    }
}

/// Answers every request line of `input` on `output`, one response line each.
fn serve(mut input: impl BufRead, mut output: impl Write) -> Result<(), String> {
    let mut line = Vec::new();
    loop {
        line.clear();
        let complete = read_line(&mut input, &mut line)
            .map_err(|error| format!("cannot read stdin: {error}"))?;
        let response = match complete {
            None => break,
            Some(false) => error_line(&format!("line longer than {MAX_LINE} bytes")),
            Some(true) => match std::str::from_utf8(&line) {
                Err(error) => error_line(&format!("line is not UTF-8: {error}")),
                Ok(text) if text.trim().is_empty() => continue,
                Ok(text) => respond(text),
            },
        };
        writeln!(output, "{response}")
            .and_then(|()| output.flush())
            .map_err(|error| format!("cannot write stdout: {error}"))?;
    }
    Ok(())
}

/// Reads one line (without its `\n`) into `line`, at most [`MAX_LINE`] bytes of it: `None` at
/// the end of input, `Some(false)` if the line was longer (the rest is read and dropped).
fn read_line(input: &mut impl BufRead, line: &mut Vec<u8>) -> std::io::Result<Option<bool>> {
    let mut any = false;
    let mut fits = true;
    loop {
        let buffer = input.fill_buf()?;
        if buffer.is_empty() {
            return Ok(any.then_some(fits));
        }
        any = true;
        let (chunk, ends) = match buffer.iter().position(|&b| b == b'\n') {
            Some(at) => (&buffer[..at], Some(at + 1)),
            None => (buffer, None),
        };
        if fits && line.len() + chunk.len() <= MAX_LINE {
            line.extend_from_slice(chunk);
        } else {
            fits = false;
            line.clear();
        }
        let consumed = ends.unwrap_or(buffer.len());
        input.consume(consumed);
        if ends.is_some() {
            return Ok(Some(fits));
        }
    }
}

/// The response line (without newline) to one request line.
fn respond(line: &str) -> String {
    match evaluate(line) {
        Ok(outputs) => outputs,
        Err(message) => error_line(&message),
    }
}

fn error_line(message: &str) -> String {
    serde_json::json!({ "error": message }).to_string()
}

/// At most [`MAX_ECHO`] characters of `text`, with `…` where it was cut.
fn echo(text: &str) -> String {
    match text.char_indices().nth(MAX_ECHO) {
        Some((at, _)) => format!("{}…", &text[..at]),
        None => text.to_string(),
    }
}

/// The fields of a request object, in order; a key given twice is an error.
struct Fields(Vec<(String, Value)>);

impl<'de> serde::Deserialize<'de> for Fields {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct ObjectVisitor;
        impl<'de> Visitor<'de> for ObjectVisitor {
            type Value = Fields;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Fields, A::Error> {
                let mut fields: Vec<(String, Value)> = Vec::new();
                while let Some((key, value)) = map.next_entry::<String, Value>()? {
                    if fields.iter().any(|(known, _)| *known == key) {
                        return Err(serde::de::Error::custom(format!(
                            "duplicate key `{}`",
                            echo(&key)
                        )));
                    }
                    fields.push((key, value));
                }
                Ok(Fields(fields))
            }
        }
        deserializer.deserialize_map(ObjectVisitor)
    }
}

impl Fields {
    fn take(&mut self, name: &str) -> Option<Value> {
        let at = self.0.iter().position(|(key, _)| key == name)?;
        Some(self.0.remove(at).1)
    }
}

/// The response to a valid request, or why it is not one.
fn evaluate(line: &str) -> Result<String, String> {
    let mut fields: Fields =
        serde_json::from_str(line).map_err(|error| format!("invalid request: {error}"))?;
    let name = match fields.take("function") {
        Some(Value::String(name)) => name,
        Some(_) => return Err("`function` must be a string".into()),
        None => return Err("missing `function`".into()),
    };
    let map = Map::from_name(&name).ok_or_else(|| {
        let known: Vec<&str> = Map::ALL.iter().map(|map| map.name()).collect();
        format!(
            "unknown function `{}` (expected one of {})",
            echo(&name),
            known.join(", ")
        )
    })?;
    let mut inputs = Vec::with_capacity(map.input_len());
    for port in map.inputs() {
        let value = fields
            .take(port.name)
            .ok_or_else(|| format!("`{name}` needs input `{}`", port.name))?;
        inputs.extend(numbers(port, &value)?);
    }
    if !fields.0.is_empty() {
        let extra: Vec<String> = fields
            .0
            .iter()
            .map(|(k, _)| format!("`{}`", echo(k)))
            .collect();
        return Err(format!(
            "`{name}` has no input(s) {}",
            echo(&extra.join(", "))
        ));
    }
    quadflat::domain::check(map, &inputs).map_err(|error| error.to_string())?;
    let mut outputs = vec![0.0; map.output_len()];
    map.evaluate(&inputs, &mut outputs)
        .map_err(|error| format!("internal error: {error}"))?;
    let mut response = serde_json::Map::new();
    let mut rest = outputs.as_slice();
    for port in map.outputs() {
        let (values, tail) = rest.split_at(port.len);
        rest = tail;
        if values.iter().any(|value| !value.is_finite()) {
            return Err(format!(
                "output `{}` of `{name}` is not finite: the input is outside the maps' domain",
                port.name
            ));
        }
        let value = match values {
            [scalar] => Value::from(*scalar),
            _ => Value::from(values.to_vec()),
        };
        response.insert(port.name.to_string(), value);
    }
    Ok(Value::Object(response).to_string())
}

/// The components of input `port` given as `value`: a finite number for a scalar, an array of
/// `port.len` finite numbers for a vector.
fn numbers(port: &Port, value: &Value) -> Result<Vec<f64>, String> {
    let finite = |value: &Value| value.as_f64().filter(|x| x.is_finite());
    if port.len == 1 {
        return finite(value)
            .map(|x| vec![x])
            .ok_or_else(|| format!("input `{}` must be a finite number", port.name));
    }
    let error = || {
        format!(
            "input `{}` must be an array of {} finite numbers",
            port.name, port.len
        )
    };
    match value {
        Value::Array(items) if items.len() == port.len => items
            .iter()
            .map(|item| finite(item).ok_or_else(error))
            .collect(),
        _ => Err(error()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadflat::maps::layout;
    use serde_json::Map as Object;

    const PARAMS: &str = "[0.5,9.81,0.0015,0.0015,0.0028]";
    /// At rest at (1, 2, 3) with yaw 0.25: every derivative zero.
    const HOVER_JET: &str = "[1,0,0,0,0, 2,0,0,0,0, 3,0,0,0,0, 0.25,0,0]";

    fn parse(response: &str) -> Object<String, Value> {
        match serde_json::from_str(response).unwrap() {
            Value::Object(fields) => fields,
            other => panic!("not an object: {other}"),
        }
    }

    fn error_of(line: &str) -> String {
        let response = parse(&respond(line));
        assert_eq!(response.len(), 1, "{response:?}");
        response["error"].as_str().unwrap().to_string()
    }

    #[test]
    fn hover_gives_the_weight_as_thrust() {
        let line = format!(r#"{{"function":"flat_to_state","jet":{HOVER_JET},"params":{PARAMS}}}"#);
        let response = parse(&respond(&line));
        let keys: Vec<&String> = response.keys().collect();
        assert_eq!(keys, ["chi", "u1"]);
        // Hovering needs thrust m g; 1e-15 relative allows the few roundings of m |alpha|.
        let u1 = response["u1"].as_f64().unwrap();
        approx::assert_relative_eq!(u1, 0.5 * 9.81, max_relative = 1e-15);
        let chi: Vec<f64> = response["chi"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        // Position and yaw pass through; attitude, velocity and rates are zero at hover.
        let expected = [1.0, 2.0, 3.0, 0.0, 0.0, 0.25, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(chi, expected);
    }

    #[test]
    fn outputs_are_printed_round_trip_exact() {
        let jet = [
            0.1, 0.2, 0.3, -0.4, 0.5, 0.6, -0.7, 0.8, 0.9, 1.1, 1.2, 1.3, -1.4, 1.5, 1.6, 0.3, 0.2,
            -0.1,
        ];
        let params = [0.5, 9.81, 0.0015, 0.0015, 0.0028];
        let line = format!(
            r#"{{"function":"flat_to_input","jet":{},"params":{}}}"#,
            Value::from(jet.to_vec()),
            Value::from(params.to_vec())
        );
        let response = parse(&respond(&line));
        let direct = quadflat::maps::flat_to_input(&jet, &params);
        let bits = |v: &Value| v.as_f64().unwrap().to_bits();
        assert_eq!(bits(&response["u1"]), direct.u1.to_bits());
        assert_eq!(bits(&response["u1_dot"]), direct.u1_dot.to_bits());
        assert_eq!(bits(&response["u1_ddot"]), direct.u1_ddot.to_bits());
        let u2: Vec<u64> = response["u2"]
            .as_array()
            .unwrap()
            .iter()
            .map(bits)
            .collect();
        assert_eq!(u2, direct.u2.map(f64::to_bits));
    }

    #[test]
    fn scalar_inputs_and_every_function_dispatch() {
        let chi = "[1,2,3,0,0,0.25,0,0,0,0,0,0]";
        let line = format!(
            r#"{{"function":"state_to_flat","chi":{chi},"xi":4.905,"xi_dot":0,"params":{PARAMS}}}"#
        );
        let z = &parse(&respond(&line))["z"];
        assert_eq!(z.as_array().unwrap().len(), layout::z::LEN);
        let line = format!(
            r#"{{"function":"linearizing_law","z":[1,0,0,0,2,0,0,0,3,0,0,0,0.25,0],"v":[0,0,0,0],"params":{PARAMS}}}"#
        );
        let response = parse(&respond(&line));
        // At hover with zero virtual input nothing changes: no thrust acceleration, no torque.
        assert_eq!(response["xi_ddot"].as_f64(), Some(0.0));
        assert_eq!(response["u2"], serde_json::json!([0.0, 0.0, 0.0]));
    }

    #[test]
    fn malformed_requests_get_an_error_each() {
        let jet = HOVER_JET;
        let chi = "[0,0,0,0,0,0,0,0,0,0,0,0]";
        let cases = [
            ("{", "invalid request"),
            ("[1]", "invalid request"),
            (r#"{"jet":[]}"#, "missing `function`"),
            (r#"{"function":3}"#, "`function` must be a string"),
            (r#"{"function":"nope"}"#, "unknown function `nope`"),
            (
                r#"{"function":"flat_to_state","jet":[1,2]}"#,
                "input `jet` must be an array of 18",
            ),
            (
                &format!(r#"{{"function":"flat_to_state","jet":{jet}}}"#),
                "needs input `params`",
            ),
            (
                &format!(
                    r#"{{"function":"flat_to_state","jet":{jet},"params":[0.5,9.81,"x",1,1]}}"#
                ),
                "input `params` must be an array of 5",
            ),
            (
                &format!(
                    r#"{{"function":"flat_to_state","jet":{jet},"params":{PARAMS},"extra":1}}"#
                ),
                "has no input(s) `extra`",
            ),
            (
                &format!(
                    r#"{{"function":"state_to_flat","chi":{chi},"xi":[1],"xi_dot":0,"params":{PARAMS}}}"#
                ),
                "input `xi` must be a finite number",
            ),
            // Free fall (z'' = -g): zero thrust, outside the domain.
            (
                &format!(
                    r#"{{"function":"flat_to_state","jet":[0,0,0,1,0, 0,0,0,0,0, 0,0,-9.81,0,0, 0,0,0],"params":{PARAMS}}}"#
                ),
                "z'' + g = 0 is outside the domain",
            ),
            (
                "{\"function\":\"flat_to_state\",\"jet\":1e999}",
                "invalid request",
            ),
            (
                &format!(
                    r#"{{"function":"flat_to_state","function":"flat_to_input","jet":{jet},"params":{PARAMS}}}"#
                ),
                "duplicate key `function`",
            ),
            (
                &format!(
                    r#"{{"function":"flat_to_state","jet":{jet},"jet":{jet},"params":{PARAMS}}}"#
                ),
                "duplicate key `jet`",
            ),
        ];
        for (line, expected) in cases {
            let error = error_of(line);
            assert!(error.contains(expected), "{line} → {error}");
        }
    }

    /// Inputs outside the documented domain, whose results would be finite but meaningless,
    /// get an error naming the input.
    #[test]
    fn inputs_outside_the_domain_are_errors() {
        let chi = |phi: f64, theta: f64| format!("[0,0,0,{phi},{theta},0,0,0,0,0,0,0]");
        let state = |chi: String, xi: f64, params: &str| {
            format!(
                r#"{{"function":"state_to_flat","chi":{chi},"xi":{xi},"xi_dot":0,"params":{params}}}"#
            )
        };
        let flat = |jet: &str, params: &str| {
            format!(r#"{{"function":"flat_to_input","jet":{jet},"params":{params}}}"#)
        };
        let drag_flat = |jet: &str, drag: &str| {
            format!(
                r#"{{"function":"drag_flat_to_input","jet":{jet},"params":{PARAMS},"drag":{drag}}}"#
            )
        };
        let law = |z: &str| {
            format!(r#"{{"function":"linearizing_law","z":{z},"v":[0,0,0,0],"params":{PARAMS}}}"#)
        };
        let cases = [
            (
                flat(HOVER_JET, "[-0.5,9.81,0.0015,0.0015,0.0028]"),
                "params `m` = -0.5",
            ),
            (
                flat(HOVER_JET, "[0.5,0,0.0015,0.0015,0.0028]"),
                "params `g` = 0",
            ),
            (
                flat(HOVER_JET, "[0.5,9.81,0,0.0015,0.0028]"),
                "params `ixx` = 0",
            ),
            (
                flat(HOVER_JET, "[0.5,9.81,0.0015,-1,0.0028]"),
                "params `iyy` = -1",
            ),
            (
                flat(HOVER_JET, "[0.5,9.81,0.0015,0.0015,-0.0028]"),
                "params `izz` = -0.0028",
            ),
            // Upside down: z'' + g < 0 gives |phi| > 90 deg with finite numbers.
            (
                flat("[0,0,1,0,0, 0,0,0,0,0, 0,0,-20,0,0, 0,0,0]", PARAMS),
                "z'' + g = -10.19",
            ),
            (law("[0,0,0,0, 0,0,0,0, 0,0,-10,0, 0,0]"), "z: z'' + g"),
            (state(chi(0.1, 0.2), 0.0, PARAMS), "xi = 0 is outside"),
            (state(chi(0.1, 0.2), -4.9, PARAMS), "xi = -4.9 is outside"),
            (state(chi(-1.6, 0.2), 4.9, PARAMS), "chi `phi` = -1.6"),
            (state(chi(0.1, -2.0), 4.9, PARAMS), "chi `theta` = -2"),
            (
                state(chi(0.1, 0.2), 4.9, "[0.5,9.81,0.0015,0.0015,0]"),
                "params `izz` = 0",
            ),
            (drag_flat(HOVER_JET, "[-0.1,0.2]"), "drag `d_xy` = -0.1"),
            // Falling at 20 m/s with d_xy = 0.5: α3 = g − 10 < 0 (the paper's z'' + g > 0).
            (
                drag_flat("[0,0,0,0,0, 0,0,0,0,0, 0,-20,0,0,0, 0,0,0]", "[0.5,0.5]"),
                "z'' + g + d_xy z' = -0.18",
            ),
            // Falling at 5 m/s with d_z = 2: the drag alone exceeds g, u1 < 0 with α3 = g > 0.
            (
                drag_flat("[0,0,0,0,0, 0,0,0,0,0, 0,-5,0,0,0, 0,0,0]", "[0,2]"),
                "the drag model's thrust per mass",
            ),
        ];
        for (line, expected) in cases {
            let error = error_of(&line);
            assert!(error.contains(expected), "{line} → {error}");
        }
        // Just inside: answered.
        assert!(parse(&respond(&state(chi(1.57, -1.57), 1e-9, PARAMS))).contains_key("z"));
    }

    #[test]
    fn echoed_input_is_truncated() {
        let long = "f".repeat(10_000);
        let error = error_of(&format!(r#"{{"function":"{long}"}}"#));
        assert!(error.len() < 300, "{} bytes", error.len());
        assert!(
            error.contains(&format!("`{}…`", "f".repeat(MAX_ECHO))),
            "{error}"
        );
        let error = error_of(&format!(
            r#"{{"function":"flat_to_state","jet":{HOVER_JET},"params":{PARAMS},"{long}":1}}"#
        ));
        assert!(error.len() < 300, "{error}");
        let error = error_of(&format!(r#"{{"function":"x","{long}":1,"{long}":2}}"#));
        assert!(
            error.len() < 300 && error.contains("duplicate key"),
            "{error}"
        );
    }

    /// The stream goes on past bad bytes, an over-long line, blank lines and a missing final
    /// newline, with one response per non-blank line, in order.
    #[test]
    fn every_line_is_answered() {
        let good = format!(r#"{{"function":"flat_to_state","jet":{HOVER_JET},"params":{PARAMS}}}"#);
        let mut input = Vec::new();
        input.extend_from_slice(b"\xff\xfe not utf-8\n");
        input.extend_from_slice(good.as_bytes());
        input.extend_from_slice(b"\n\n   \n");
        input.extend(std::iter::repeat_n(b'x', MAX_LINE + 1));
        input.extend_from_slice(b"\n");
        input.extend(std::iter::repeat_n(b' ', MAX_LINE));
        input.extend_from_slice(b"{\"function\":1}\n");
        input.extend_from_slice(good.as_bytes());
        let mut output = Vec::new();
        serve(
            std::io::BufReader::with_capacity(7, input.as_slice()),
            &mut output,
        )
        .unwrap();
        let lines: Vec<Object<String, Value>> = String::from_utf8(output)
            .unwrap()
            .lines()
            .map(parse)
            .collect();
        assert_eq!(lines.len(), 5, "{lines:?}");
        assert!(lines[0]["error"].as_str().unwrap().contains("not UTF-8"));
        assert!(lines[1].contains_key("u1"));
        assert!(lines[2]["error"]
            .as_str()
            .unwrap()
            .contains("longer than 65536 bytes"));
        assert!(lines[3]["error"].as_str().unwrap().contains("longer than"));
        assert!(lines[4].contains_key("u1"));
    }

    /// A closed or failing stdout ends the run with an error, not a panic.
    #[test]
    fn a_failing_output_is_an_error() {
        struct Closed;
        impl Write for Closed {
            fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
                Err(std::io::ErrorKind::BrokenPipe.into())
            }
            fn flush(&mut self) -> std::io::Result<()> {
                Ok(())
            }
        }
        let error = serve(b"{}\n".as_slice(), Closed).unwrap_err();
        assert!(error.starts_with("cannot write stdout"), "{error}");
    }
}
