//! The elementary functions generated code calls, by absolute path, so that
//! the generated laws do not depend on the caller's imports.

macro_rules! unary {
    ($($(#[$doc:meta])* $name:ident => $method:ident;)*) => {$(
        $(#[$doc])*
        #[inline(always)]
        pub fn $name(x: f64) -> f64 {
            x.$method()
        }
    )*};
}

unary! {
    /// √x.
    sqrt => sqrt;
    /// eˣ.
    exp => exp;
    /// Natural logarithm.
    ln => ln;
    /// Base-10 logarithm.
    log10 => log10;
    /// ln(1 + x), accurate near 0.
    ln_1p => ln_1p;
    /// Sine.
    sin => sin;
    /// Cosine.
    cos => cos;
    /// Tangent.
    tan => tan;
    /// Hyperbolic sine.
    sinh => sinh;
    /// Hyperbolic cosine.
    cosh => cosh;
    /// Hyperbolic tangent.
    tanh => tanh;
    /// Arctangent.
    atan => atan;
}

/// xⁿ for an integer n.
#[inline(always)]
pub fn powi(x: f64, n: i32) -> f64 {
    x.powi(n)
}

/// xʸ.
#[inline(always)]
pub fn powf(x: f64, y: f64) -> f64 {
    x.powf(y)
}
