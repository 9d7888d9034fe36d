//! `fn_table!`: a struct of C function pointers resolved from a loaded library by symbol
//! name, the first missing symbol being the error.

macro_rules! fn_table {
    ($(#[$meta:meta])* $table:ident { $($field:ident = $symbol:literal : fn($($arg:ty),*) $(-> $ret:ty)?;)* }) => {
        $(#[$meta])*
        // Every function is resolved so that an incomplete library is rejected when it
        // loads, as FMPy does; not every one is called.
        #[allow(non_snake_case, dead_code)]
        pub struct $table {
            $(pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?,)*
        }

        impl $table {
            /// Resolves every function; the first missing symbol is the error.
            fn load(lib: &Library) -> Result<Self, String> {
                Ok($table {
                    $($field: unsafe {
                        // SAFETY: the FMI standard fixes the signature of each symbol.
                        *lib.get::<unsafe extern "C" fn($($arg),*) $(-> $ret)?>(concat!($symbol, "\0").as_bytes())
                            .map_err(|_| format!("the library does not export {}", $symbol))?
                    },)*
                })
            }
        }
    };
}
