//! Checks an [`IrFile`] and turns each instruction tape into single-assignment form: every
//! value is named by the position of the instruction that computes it, and every operand
//! refers to such a value instead of a (reused) CasADi work slot.

use crate::error::EmitError;
use crate::ir::{IrFile, IrFunction, Operands, Port, RawInstruction};
use crate::ops::{BinaryOp, OpKind, UnaryOp};

/// A value: the position in the IR instruction list of the instruction that computes it.
pub type ValueId = usize;

/// What a value is computed from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Expr {
    /// Component `nz` of input `input`.
    Input {
        input: usize,
        nz: usize,
    },
    /// A finite constant.
    Const(f64),
    Unary(UnaryOp, ValueId),
    Binary(BinaryOp, ValueId, ValueId),
}

/// A checked function.
#[derive(Clone, Debug, PartialEq)]
pub struct Function {
    pub name: String,
    pub equations: String,
    pub summary: String,
    pub inputs: Vec<Port>,
    pub outputs: Vec<Port>,
    /// Computed values in tape order (an `ASSIGN` computes nothing and has no entry).
    pub values: Vec<(ValueId, Expr)>,
    /// For each output, the value of each of its components.
    pub output_values: Vec<Vec<ValueId>>,
}

/// A checked IR file.
#[derive(Clone, Debug, PartialEq)]
pub struct Module {
    pub casadi_version: String,
    pub source_sha256: String,
    pub functions: Vec<Function>,
    /// The layout of every vector port name, in order of first appearance.
    pub layouts: Vec<Layout>,
}

/// The layout of a vector port: the same name has the same components in every function, so it
/// is emitted once as named index constants (`codegen/IR.md`, "Layouts").
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    pub name: String,
    /// The doc of the first port with this name.
    pub doc: String,
    pub components: Vec<String>,
    /// The derivative chains, if the components are a sequence of them (see [`chains`]).
    pub chains: Option<Vec<Chain>>,
}

/// A run `a, a_d1, …, a_d(len−1)` of consecutive components: a quantity and its derivatives.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Chain {
    pub name: String,
    pub start: usize,
    pub len: usize,
}

/// Names the emitted layout modules define besides the component constants.
pub const LAYOUT_ITEMS: [&str; 5] = ["len", "names", "chains", "chain_start", "chain_len"];

/// Local variables of the emitted `Map::evaluate`, which no input may be named.
const DISPATCH_LOCALS: [&str; 9] = [
    "rest",
    "result",
    "slot",
    "inputs",
    "outputs",
    "input_error",
    "output_error",
    "expected",
    "got",
];

/// Names of the emitted dispatch items, which no function's output struct may take.
pub const DISPATCH_ITEMS: [&str; 3] = ["Map", "Port", "LengthError"];

/// Checks every function of `file` (see `codegen/IR.md` for the rules).
///
/// # Errors
/// The first violation found, naming the function and, where there is one, the instruction.
pub fn validate(file: IrFile) -> Result<Module, EmitError> {
    let mut functions: Vec<Function> = Vec::with_capacity(file.functions.len());
    for raw in file.functions {
        let function = validate_function(raw)?;
        let struct_name = upper_camel_case(&function.name);
        if let Some(other) = functions
            .iter()
            .find(|other| upper_camel_case(&other.name) == struct_name)
        {
            return Err(EmitError::Signature {
                function: function.name,
                message: format!("name clashes with function `{}`", other.name),
            });
        }
        if DISPATCH_ITEMS.contains(&struct_name.as_str()) {
            return Err(EmitError::Signature {
                function: function.name,
                message: format!("output struct `{struct_name}` clashes with the dispatch API"),
            });
        }
        functions.push(function);
    }
    let layouts = layouts(&functions)?;
    Ok(Module {
        casadi_version: file.casadi_version,
        source_sha256: file.source_sha256,
        functions,
        layouts,
    })
}

/// One [`Layout`] per vector port name; an error if two ports of one name differ in components.
fn layouts(functions: &[Function]) -> Result<Vec<Layout>, EmitError> {
    let mut layouts: Vec<Layout> = Vec::new();
    for function in functions {
        for port in function.inputs.iter().chain(&function.outputs) {
            if port.size == 1 {
                continue;
            }
            let error = |message: String| EmitError::Signature {
                function: function.name.clone(),
                message: format!("port `{}`: {message}", port.name),
            };
            if let Some(known) = layouts.iter().find(|layout| layout.name == port.name) {
                if known.components != port.components {
                    return Err(error(
                        "components differ from another port of this name".into(),
                    ));
                }
                continue;
            }
            for (index, component) in port.components.iter().enumerate() {
                check_identifier(component).map_err(|m| error(format!("component {m}")))?;
                if LAYOUT_ITEMS.contains(&component.as_str()) {
                    return Err(error(format!(
                        "component `{component}` clashes with the layout constant `{}`",
                        component.to_ascii_uppercase()
                    )));
                }
                if port.components[..index].contains(component) {
                    return Err(error(format!("duplicate component `{component}`")));
                }
            }
            layouts.push(Layout {
                name: port.name.clone(),
                doc: port.doc.clone(),
                components: port.components.clone(),
                chains: chains(&port.components),
            });
        }
    }
    Ok(layouts)
}

/// The derivative chains of `components`, if it is a sequence of runs `a, a_d1, …, a_dn` of
/// distinct quantities `a`, at least one of them with a derivative; `None` otherwise.
#[must_use]
pub fn chains(components: &[String]) -> Option<Vec<Chain>> {
    let mut chains: Vec<Chain> = Vec::new();
    for (index, component) in components.iter().enumerate() {
        let (base, order) = match component.rsplit_once("_d") {
            Some((base, digits))
                if !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit()) =>
            {
                (base, digits.parse::<usize>().ok()?)
            }
            _ => (component.as_str(), 0),
        };
        let extends = |chain: &Chain| order > 0 && chain.name == base && chain.len == order;
        if let Some(chain) = chains.last_mut().filter(|chain| extends(chain)) {
            chain.len += 1;
        } else if order == 0 && !chains.iter().any(|chain| chain.name == base) {
            chains.push(Chain {
                name: base.to_string(),
                start: index,
                len: 1,
            });
        } else {
            return None;
        }
    }
    chains.iter().any(|chain| chain.len > 1).then_some(chains)
}

/// `flat_to_state` → `FlatToState`.
#[must_use]
pub fn upper_camel_case(snake: &str) -> String {
    snake
        .split('_')
        .flat_map(|word| {
            let mut chars = word.chars();
            chars
                .next()
                .map(|first| first.to_ascii_uppercase())
                .into_iter()
                .chain(chars)
        })
        .collect()
}

fn validate_function(raw: IrFunction) -> Result<Function, EmitError> {
    let signature_error = |message: String| EmitError::Signature {
        function: raw.name.clone(),
        message,
    };
    check_identifier(&raw.name).map_err(|m| signature_error(format!("function name {m}")))?;
    for (ports, kind) in [(&raw.inputs, "input"), (&raw.outputs, "output")] {
        for (index, port) in ports.iter().enumerate() {
            check_port(port, kind == "input")
                .map_err(|m| signature_error(format!("{kind} `{}`: {m}", port.name)))?;
            if ports[..index].iter().any(|other| other.name == port.name) {
                return Err(signature_error(format!("duplicate {kind} `{}`", port.name)));
            }
        }
    }
    if raw.outputs.is_empty() {
        return Err(signature_error("has no outputs".into()));
    }

    let mut tape = Tape {
        function: &raw,
        slots: vec![None; raw.n_work],
        values: Vec::with_capacity(raw.instructions.len()),
        output_values: raw.outputs.iter().map(|o| vec![None; o.size]).collect(),
    };
    for (position, instruction) in raw.instructions.iter().enumerate() {
        tape.step(position, instruction)?;
    }
    let mut output_values = Vec::with_capacity(raw.outputs.len());
    for (port, components) in raw.outputs.iter().zip(tape.output_values) {
        let mut values = Vec::with_capacity(port.size);
        for (nz, value) in components.into_iter().enumerate() {
            values.push(value.ok_or_else(|| EmitError::OutputNotWritten {
                function: raw.name.clone(),
                output: port.name.clone(),
                nz,
            })?);
        }
        output_values.push(values);
    }
    Ok(Function {
        values: tape.values,
        output_values,
        name: raw.name,
        equations: raw.equations,
        summary: raw.summary,
        inputs: raw.inputs,
        outputs: raw.outputs,
    })
}

/// The state of the single-assignment conversion of one tape.
struct Tape<'a> {
    function: &'a IrFunction,
    /// The value last written to each work slot.
    slots: Vec<Option<ValueId>>,
    values: Vec<(ValueId, Expr)>,
    output_values: Vec<Vec<Option<ValueId>>>,
}

impl Tape<'_> {
    fn step(&mut self, position: usize, raw: &RawInstruction) -> Result<(), EmitError> {
        let kind = OpKind::from_name(&raw.op).ok_or_else(|| EmitError::UnknownOp {
            function: self.function.name.clone(),
            position,
            op: raw.op.clone(),
        })?;
        self.check_fields(position, raw, kind)?;
        let operands = match &raw.operands {
            Some(Operands::List(slots)) => slots
                .iter()
                .map(|&slot| self.read(position, slot))
                .collect::<Result<Vec<_>, _>>()?,
            Some(Operands::One(slot)) => vec![self.read(position, *slot)?],
            None => Vec::new(),
        };
        let expr = match kind {
            OpKind::Input => Expr::Input {
                input: self.port_index(position, raw.input, &self.function.inputs, "input")?,
                nz: self.nz_index(position, raw.input, raw.nz, &self.function.inputs)?,
            },
            OpKind::Output => return self.write_output(position, raw, operands[0]),
            OpKind::Const => {
                let value = raw.value.unwrap_or(f64::NAN);
                if !value.is_finite() {
                    return Err(EmitError::NonFiniteConstant {
                        function: self.function.name.clone(),
                        position,
                    });
                }
                Expr::Const(value)
            }
            OpKind::Assign => return self.write(position, raw.out, operands[0]),
            OpKind::Unary(op) => Expr::Unary(op, operands[0]),
            OpKind::Binary(op) => Expr::Binary(op, operands[0], operands[1]),
        };
        self.values.push((position, expr));
        self.write(position, raw.out, position)
    }

    /// Checks that `raw` has exactly the fields its op uses, with the right operand count.
    fn check_fields(
        &self,
        position: usize,
        raw: &RawInstruction,
        kind: OpKind,
    ) -> Result<(), EmitError> {
        let (needed, arity): (&[&str], Option<usize>) = match kind {
            OpKind::Input => (&["out", "input", "nz"], None),
            OpKind::Output => (&["in", "output", "nz"], None),
            OpKind::Const => (&["out", "value"], None),
            OpKind::Assign | OpKind::Unary(_) => (&["out", "in"], Some(1)),
            OpKind::Binary(_) => (&["out", "in"], Some(2)),
        };
        let present = [
            ("out", raw.out.is_some()),
            ("in", raw.operands.is_some()),
            ("input", raw.input.is_some()),
            ("output", raw.output.is_some()),
            ("nz", raw.nz.is_some()),
            ("value", raw.value.is_some()),
        ];
        let error = |message: String| EmitError::Instruction {
            function: self.function.name.clone(),
            position,
            message,
        };
        for (field, is_present) in present {
            match (needed.contains(&field), is_present) {
                (true, false) => {
                    return Err(error(format!("op `{}` needs field `{field}`", raw.op)))
                }
                (false, true) => {
                    return Err(error(format!("op `{}` has no field `{field}`", raw.op)))
                }
                _ => {}
            }
        }
        match (&raw.operands, arity) {
            (Some(Operands::List(slots)), Some(arity)) if slots.len() != arity => {
                Err(error(format!(
                    "op `{}` takes {arity} operand(s), got {}",
                    raw.op,
                    slots.len()
                )))
            }
            (Some(Operands::One(_)), Some(_)) => Err(error(format!(
                "op `{}` takes a list of operands in `in`",
                raw.op
            ))),
            (Some(Operands::List(_)), None) => Err(error(format!(
                "op `{}` takes a single slot in `in`",
                raw.op
            ))),
            _ => Ok(()),
        }
    }

    fn check_slot(&self, position: usize, slot: usize) -> Result<(), EmitError> {
        if slot < self.slots.len() {
            Ok(())
        } else {
            Err(EmitError::SlotOutOfRange {
                function: self.function.name.clone(),
                position,
                slot,
                n_work: self.slots.len(),
            })
        }
    }

    fn read(&self, position: usize, slot: usize) -> Result<ValueId, EmitError> {
        self.check_slot(position, slot)?;
        self.slots[slot].ok_or_else(|| EmitError::UnwrittenSlot {
            function: self.function.name.clone(),
            position,
            slot,
        })
    }

    fn write(
        &mut self,
        position: usize,
        slot: Option<usize>,
        value: ValueId,
    ) -> Result<(), EmitError> {
        let slot = slot.unwrap_or(usize::MAX);
        self.check_slot(position, slot)?;
        self.slots[slot] = Some(value);
        Ok(())
    }

    fn write_output(
        &mut self,
        position: usize,
        raw: &RawInstruction,
        value: ValueId,
    ) -> Result<(), EmitError> {
        let output = self.port_index(position, raw.output, &self.function.outputs, "output")?;
        let nz = self.nz_index(position, raw.output, raw.nz, &self.function.outputs)?;
        let component = &mut self.output_values[output][nz];
        if component.is_some() {
            return Err(EmitError::OutputWrittenTwice {
                function: self.function.name.clone(),
                output: self.function.outputs[output].name.clone(),
                nz,
            });
        }
        *component = Some(value);
        Ok(())
    }

    fn port_index(
        &self,
        position: usize,
        index: Option<usize>,
        ports: &[Port],
        kind: &str,
    ) -> Result<usize, EmitError> {
        let index = index.unwrap_or(usize::MAX);
        if index < ports.len() {
            Ok(index)
        } else {
            Err(EmitError::PortOutOfRange {
                function: self.function.name.clone(),
                position,
                message: format!("{kind} {index} does not exist ({} {kind}s)", ports.len()),
            })
        }
    }

    /// Checks `nz` against the size of port `index` (already checked to exist).
    fn nz_index(
        &self,
        position: usize,
        index: Option<usize>,
        nz: Option<usize>,
        ports: &[Port],
    ) -> Result<usize, EmitError> {
        let port = &ports[index.unwrap_or(0)];
        let nz = nz.unwrap_or(usize::MAX);
        if nz < port.size {
            Ok(nz)
        } else {
            Err(EmitError::PortOutOfRange {
                function: self.function.name.clone(),
                position,
                message: format!(
                    "component {nz} of `{}` does not exist (size {})",
                    port.name, port.size
                ),
            })
        }
    }
}

fn check_port(port: &Port, is_input: bool) -> Result<(), String> {
    check_identifier(&port.name)?;
    if is_input && is_temporary_name(&port.name) {
        return Err("clashes with the temporaries `t0`, `t1`, ...".into());
    }
    if is_input && DISPATCH_LOCALS.contains(&port.name.as_str()) {
        return Err("clashes with a local variable of `Map::evaluate`".into());
    }
    if port.size == 0 {
        return Err("size 0".into());
    }
    if port.components.len() != port.size {
        return Err(format!(
            "{} component names for size {}",
            port.components.len(),
            port.size
        ));
    }
    Ok(())
}

/// A lower-case Rust identifier that is not a keyword and does not start with `_`.
fn check_identifier(name: &str) -> Result<(), String> {
    let mut chars = name.chars();
    let well_formed = chars.next().is_some_and(|c| c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if well_formed && syn::parse_str::<syn::Ident>(name).is_ok() {
        Ok(())
    } else {
        Err(format!("`{name}` is not a lower-case Rust identifier"))
    }
}

fn is_temporary_name(name: &str) -> bool {
    name.strip_prefix('t')
        .is_some_and(|digits| !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camel_case_of_the_contract_names() {
        assert_eq!(upper_camel_case("flat_to_state"), "FlatToState");
        assert_eq!(upper_camel_case("linearizing_law"), "LinearizingLaw");
        assert_eq!(upper_camel_case("f2"), "F2");
    }

    #[test]
    fn identifiers() {
        for good in ["jet", "xi_dot", "u1", "t"] {
            assert_eq!(check_identifier(good), Ok(()), "{good}");
        }
        for bad in ["", "Jet", "_x", "1x", "x-y", "fn", "self", "x y"] {
            assert!(check_identifier(bad).is_err(), "{bad}");
        }
        assert!(is_temporary_name("t12"));
        assert!(!is_temporary_name("t"));
        assert!(!is_temporary_name("theta"));
    }

    fn names(text: &str) -> Vec<String> {
        text.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn chains_of_the_contract_layouts() {
        let jet = chains(&names("x x_d1 x_d2 y y_d1 y_d2 psi psi_d1")).unwrap();
        let summary: Vec<(&str, usize, usize)> = jet
            .iter()
            .map(|c| (c.name.as_str(), c.start, c.len))
            .collect();
        assert_eq!(summary, [("x", 0, 3), ("y", 3, 3), ("psi", 6, 2)]);
        // A chain needs order 0 first and consecutive orders, one run per quantity, and one
        // derivative somewhere.
        for not_chained in [
            "x y z phi x_d1 y_d1",
            "x_d4 y_d4",
            "x x_d2",
            "x x_d1 y x_d2",
            "x x_d1 x",
            "m g ixx",
            "q_d0",
        ] {
            assert_eq!(chains(&names(not_chained)), None, "{not_chained}");
        }
    }
}
