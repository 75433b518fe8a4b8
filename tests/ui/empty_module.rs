use blf_runtime::blf_controller;

#[blf_controller]
mod plant {}

fn main() {}
