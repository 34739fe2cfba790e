//! The items emitted beside the maps, so that no consumer writes a layout or a dispatch by hand:
//!
//! - `pub mod layout`: one module per vector port name (`layout::jet`, `layout::chi`, …) with
//!   `LEN`, `NAMES`, one `usize` index constant per component (`X_D2`, `PHI`, …) and, for a
//!   layout made of derivative chains, `CHAINS`, `CHAIN_START` and `CHAIN_LEN`.
//! - `Port`, `Map` and `LengthError`: the maps by name, with their ports, evaluated on flat
//!   slices (every input's components concatenated in port order, likewise the outputs) of
//!   either scalar.
//! - `Scalar`: the trait naming every map as an associated function of its scalar type
//!   (`R::flat_to_state(&jet, &params)` in code generic over `R: Scalar`), with one `impl` per
//!   emitted type that calls that type's functions.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::emit::port_type;
use crate::ir::Port;
use crate::validate::{upper_camel_case, Function, Layout};

/// The signature of `function` in the scalar type `scalar` (`Self` in the trait), returning its
/// output struct in that scalar.
fn signature(function: &Function, scalar: &proc_macro2::Ident) -> TokenStream {
    let fn_name = format_ident!("{}", function.name);
    let struct_name = format_ident!("{}", upper_camel_case(&function.name));
    let params = function.inputs.iter().map(|port| {
        let name = format_ident!("{}", port.name);
        let ty = port_type(port, scalar);
        if port.size == 1 {
            quote! { #name: #ty }
        } else {
            quote! { #name: &#ty }
        }
    });
    quote! { fn #fn_name(#(#params),*) -> #struct_name<#scalar> }
}

/// The trait `Scalar`: one associated function per map.
pub fn emit_scalar_trait(functions: &[Function]) -> TokenStream {
    let methods = functions.iter().map(|function| {
        let doc = format!(
            " [`{}`] ({}) in this scalar type.",
            function.name,
            crate::emit::sentence(&function.equations).trim_end_matches('.')
        );
        let signature = signature(function, &format_ident!("Self"));
        quote! {
            #[doc = #doc]
            #[must_use]
            #signature;
        }
    });
    quote! {
        /// The floating-point types the maps are emitted for, `f64` (the functions of this
        /// module) and `f32` (module `f32`, the same tapes with their constants rounded to `f32`
        /// and `f32` arithmetic throughout): every map as an associated function of its scalar, so
        /// that code generic over `R: Scalar` calls `R::flat_to_state(&jet, &params)`. Each
        /// implementation calls the functions of its type (inlined: no cost over a direct call).
        pub trait Scalar: Copy + core::fmt::Debug + PartialEq {
            #(#methods)*
        }
    }
}

/// `impl Scalar for <scalar>`: each method calls the free function of the same name in the
/// current module (the maps of that scalar).
pub fn emit_scalar_impl(functions: &[Function], scalar: proc_macro2::Ident) -> TokenStream {
    let methods = functions.iter().map(|function| {
        let fn_name = format_ident!("{}", function.name);
        let arguments = function
            .inputs
            .iter()
            .map(|port| format_ident!("{}", port.name));
        let signature = signature(function, &scalar);
        quote! {
            #[inline]
            #signature {
                #fn_name(#(#arguments),*)
            }
        }
    });
    let doc = format!(" The maps in `{scalar}`: the functions of this module.");
    quote! {
        #[doc = #doc]
        impl Scalar for #scalar {
            #(#methods)*
        }
    }
}

/// The `layout` module: named indices of every vector port.
pub fn emit_layouts(layouts: &[Layout]) -> TokenStream {
    let modules = layouts.iter().map(emit_layout);
    quote! {
        /// Named indices of the vector inputs and outputs of the maps, one module per port name
        /// (the same name has the same layout in every map): `LEN`, `NAMES` and one constant per
        /// component; for a layout of derivative chains also `CHAINS`, `CHAIN_START` and
        /// `CHAIN_LEN`. Emitted from the contract of `codegen/contract.py`.
        pub mod layout {
            #(#modules)*
        }
    }
}

fn emit_layout(layout: &Layout) -> TokenStream {
    let module = format_ident!("{}", layout.name);
    let len = Literal::usize_unsuffixed(layout.components.len());
    let names = &layout.components;
    let constants = layout.components.iter().enumerate().map(|(index, name)| {
        let constant = format_ident!("{}", name.to_ascii_uppercase());
        let doc = format!(" Index of `{name}`.");
        let index = Literal::usize_unsuffixed(index);
        quote! {
            #[doc = #doc]
            pub const #constant: usize = #index;
        }
    });
    let chains = layout.chains.as_ref().map(|chains| {
        let count = Literal::usize_unsuffixed(chains.len());
        let chain_names = chains.iter().map(|chain| &chain.name);
        let starts = chains
            .iter()
            .map(|chain| Literal::usize_unsuffixed(chain.start));
        let lens = chains
            .iter()
            .map(|chain| Literal::usize_unsuffixed(chain.len));
        quote! {
            /// The quantities whose derivative chains make up this layout, in order.
            pub const CHAINS: [&str; #count] = [#(#chain_names),*];
            /// Index of the first component (the quantity itself) of each chain.
            pub const CHAIN_START: [usize; #count] = [#(#starts),*];
            /// Number of components of each chain (the quantity and its derivatives).
            pub const CHAIN_LEN: [usize; #count] = [#(#lens),*];
        }
    });
    let doc = format!(
        " Layout of `{}`: {}",
        layout.name,
        crate::emit::sentence(&layout.doc)
    );
    quote! {
        #[doc = #doc]
        pub mod #module {
            /// Number of components.
            pub const LEN: usize = #len;
            /// Component names, in order.
            pub const NAMES: [&str; #len] = [#(#names),*];
            #(#constants)*
            #chains
        }
    }
}

/// `Port`, `Map` and `LengthError`.
pub fn emit_dispatch(functions: &[Function]) -> TokenStream {
    let variants: Vec<proc_macro2::Ident> = functions
        .iter()
        .map(|function| format_ident!("{}", upper_camel_case(&function.name)))
        .collect();
    let count = Literal::usize_unsuffixed(functions.len());
    let names = functions.iter().map(|function| &function.name);
    let names_again = names.clone();
    let ports = |select: fn(&Function) -> &[Port]| {
        functions
            .iter()
            .zip(&variants)
            .map(move |(function, variant)| {
                let ports = select(function).iter().map(port_value);
                quote! { Map::#variant => &[#(#ports),*] }
            })
            .collect::<Vec<_>>()
    };
    let inputs = ports(|f| &f.inputs);
    let outputs = ports(|f| &f.outputs);
    let total = |select: fn(&Function) -> &[Port]| {
        functions
            .iter()
            .zip(&variants)
            .map(move |(function, variant)| {
                let len = Literal::usize_unsuffixed(select(function).iter().map(|p| p.size).sum());
                quote! { Map::#variant => #len }
            })
            .collect::<Vec<_>>()
    };
    let input_lens = total(|f| &f.inputs);
    let output_lens = total(|f| &f.outputs);
    let largest = |select: fn(&Function) -> &[Port]| {
        let len = functions
            .iter()
            .map(|function| select(function).iter().map(|p| p.size).sum::<usize>())
            .max()
            .unwrap_or(0);
        Literal::usize_unsuffixed(len)
    };
    let (max_input, max_output) = (largest(|f| &f.inputs), largest(|f| &f.outputs));
    let arms = functions
        .iter()
        .zip(&variants)
        .map(|(function, variant)| evaluate_arm(function, variant));
    quote! {
        /// One input or output of a map, as [`Map::inputs`] and [`Map::outputs`] list them.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub struct Port {
            /// The argument or output-field name.
            pub name: &'static str,
            /// Number of components (1 for a scalar).
            pub len: usize,
            /// Component names, in order.
            pub components: &'static [&'static str],
        }

        /// The maps by name, for code that chooses one at run time (cross-checks, bindings,
        /// benchmarks). [`Map::evaluate`] takes every input's components concatenated in the
        /// order of [`Map::inputs`] and writes the outputs likewise, in either [`Scalar`].
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Map { #(#variants),* }

        /// Why [`Map::evaluate`] refused its slices: a length that is not the map's.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum LengthError {
            /// The inputs slice has `got` values, the map takes `expected`.
            Inputs { expected: usize, got: usize },
            /// The outputs slice has room for `got` values, the map writes `expected`.
            Outputs { expected: usize, got: usize },
        }

        impl core::fmt::Display for LengthError {
            fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                match self {
                    LengthError::Inputs { expected, got } => {
                        write!(f, "{got} input values for a map that takes {expected}")
                    }
                    LengthError::Outputs { expected, got } => {
                        write!(f, "room for {got} output values for a map that writes {expected}")
                    }
                }
            }
        }

        impl Map {
            /// Every map, in the order of the contract.
            pub const ALL: [Map; #count] = [#(Map::#variants),*];

            /// The largest [`Map::input_len`] of all maps (a buffer for any map's inputs).
            pub const MAX_INPUT_LEN: usize = #max_input;

            /// The largest [`Map::output_len`] of all maps (a buffer for any map's outputs).
            pub const MAX_OUTPUT_LEN: usize = #max_output;

            /// The function name, e.g. `"flat_to_state"`.
            #[must_use]
            pub const fn name(self) -> &'static str {
                match self { #(Map::#variants => #names),* }
            }

            /// The map of function name `name`, if there is one.
            #[must_use]
            pub fn from_name(name: &str) -> Option<Map> {
                match name {
                    #(#names_again => Some(Map::#variants),)*
                    _ => None,
                }
            }

            /// The inputs, in argument order.
            #[must_use]
            pub const fn inputs(self) -> &'static [Port] {
                match self { #(#inputs),* }
            }

            /// The outputs, in the order of the output struct's fields.
            #[must_use]
            pub const fn outputs(self) -> &'static [Port] {
                match self { #(#outputs),* }
            }

            /// Total number of input components.
            #[must_use]
            pub const fn input_len(self) -> usize {
                match self { #(#input_lens),* }
            }

            /// Total number of output components.
            #[must_use]
            pub const fn output_len(self) -> usize {
                match self { #(#output_lens),* }
            }

            /// Evaluates the map on `inputs` (every input's components, concatenated in the
            /// order of [`Map::inputs`]) into `outputs` (likewise, [`Map::outputs`]); exactly
            /// the map's function in the scalar `R` (`f64` or `f32`), with the same bits.
            ///
            /// # Errors
            /// [`LengthError`] if `inputs` does not have [`Map::input_len`] values or `outputs`
            /// not [`Map::output_len`]; then `outputs` is left unchanged.
            pub fn evaluate<R: Scalar>(
                self,
                inputs: &[R],
                outputs: &mut [R],
            ) -> Result<(), LengthError> {
                let (expected, got) = (self.input_len(), inputs.len());
                let input_error = LengthError::Inputs { expected, got };
                if got != expected {
                    return Err(input_error);
                }
                let (expected, got) = (self.output_len(), outputs.len());
                let output_error = LengthError::Outputs { expected, got };
                if got != expected {
                    return Err(output_error);
                }
                match self { #(#arms)* }
                Ok(())
            }
        }
    }
}

fn port_value(port: &Port) -> TokenStream {
    let name = &port.name;
    let len = Literal::usize_unsuffixed(port.size);
    let components = &port.components;
    quote! { Port { name: #name, len: #len, components: &[#(#components),*] } }
}

/// The arm of `Map::evaluate` for one map: split the slices port by port (the lengths are
/// checked already, so the `else` branches are never taken), call, copy the outputs.
fn evaluate_arm(function: &Function, variant: &proc_macro2::Ident) -> TokenStream {
    let fn_name = format_ident!("{}", function.name);
    let take_inputs = function.inputs.iter().map(|port| {
        let name = format_ident!("{}", port.name);
        if port.size == 1 {
            quote! { let Some((&#name, rest)) = rest.split_first() else { return Err(input_error) }; }
        } else {
            let size = Literal::usize_unsuffixed(port.size);
            quote! {
                let Some((#name, rest)) = rest.split_first_chunk::<#size>() else {
                    return Err(input_error)
                };
            }
        }
    });
    let arguments = function
        .inputs
        .iter()
        .map(|port| format_ident!("{}", port.name));
    let put_outputs = function.outputs.iter().map(|port| {
        let name = format_ident!("{}", port.name);
        if port.size == 1 {
            quote! {
                let Some((slot, rest)) = rest.split_first_mut() else { return Err(output_error) };
                *slot = result.#name;
            }
        } else {
            let size = Literal::usize_unsuffixed(port.size);
            quote! {
                let Some((slot, rest)) = rest.split_first_chunk_mut::<#size>() else {
                    return Err(output_error)
                };
                *slot = result.#name;
            }
        }
    });
    quote! {
        Map::#variant => {
            let rest = inputs;
            #(#take_inputs)*
            let _ = rest;
            let result = R::#fn_name(#(#arguments),*);
            let rest = outputs;
            #(#put_outputs)*
            let _ = rest;
        }
    }
}
