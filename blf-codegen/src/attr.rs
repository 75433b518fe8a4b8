//! The arguments of `#[blf_controller(...)]`.

use syn::parse::{ParseStream, Parser};
use syn::{Ident, Token};

/// A backstepping law the macro can generate.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Law {
    /// The paper's unified asymmetric BLF, struct `Unified`.
    Unified,
}

/// Parsed attribute arguments.
#[derive(Debug)]
pub struct Args {
    pub laws: Vec<Law>,
}

const USAGE: &str = "#[blf_controller] takes no argument or `laws(unified)`";

/// Parses `laws(unified, ...)`; no argument means `laws(unified)`.
pub fn parse(tokens: proc_macro2::TokenStream) -> syn::Result<Args> {
    let parser = |input: ParseStream| -> syn::Result<Args> {
        let mut laws = Vec::new();
        let mut errors = crate::errors::Errors::default();
        while !input.is_empty() {
            let key: Ident = input.parse()?;
            if key == "laws" {
                let content;
                syn::parenthesized!(content in input);
                let names = content.parse_terminated(Ident::parse_any_ident, Token![,])?;
                for name in names {
                    if name == "unified" {
                        if !laws.contains(&Law::Unified) {
                            laws.push(Law::Unified);
                        }
                    } else {
                        errors.push_spanned(
                            &name,
                            format!("unknown law `{name}`; available laws: `unified`"),
                        );
                    }
                }
            } else {
                // Skip whatever value follows so the error stays on the key.
                while !input.is_empty() && !input.peek(Token![,]) {
                    input.parse::<proc_macro2::TokenTree>()?;
                }
                errors.push_spanned(&key, format!("unknown argument `{key}`; {USAGE}"));
            }
            if input.is_empty() {
                break;
            }
            input.parse::<Token![,]>()?;
        }
        if laws.is_empty() {
            laws.push(Law::Unified);
        }
        errors.finish(Args { laws })
    };
    parser.parse2(tokens)
}

trait ParseAnyIdent {
    fn parse_any_ident(input: ParseStream) -> syn::Result<Ident>;
}

impl ParseAnyIdent for Ident {
    fn parse_any_ident(input: ParseStream) -> syn::Result<Ident> {
        input.parse()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    #[test]
    fn defaults_and_errors() {
        assert_eq!(parse(quote!()).unwrap().laws, vec![Law::Unified]);
        assert_eq!(
            parse(quote!(laws(unified))).unwrap().laws,
            vec![Law::Unified]
        );
        let e = parse(quote!(laws(foo), bar = 3)).unwrap_err();
        let messages: Vec<String> = e.into_iter().map(|e| e.to_string()).collect();
        assert_eq!(messages.len(), 2, "{messages:?}");
        assert!(messages[0].contains("unknown law `foo`"));
        assert!(messages[1].contains("unknown argument `bar`"));
    }
}
