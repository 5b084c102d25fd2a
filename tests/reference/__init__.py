"""Pure-numpy reference implementations of parakin's Rust hot paths.

Readable, slow and independent of the compiled extension: each function cites the
paper equation it implements. The test-suite checks the Rust code against them.
"""
