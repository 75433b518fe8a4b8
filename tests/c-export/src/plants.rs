// The plants and laws the C export is proved on; included by build.rs and
// by the `export-plants` binary, so both export the same modules.

/// `(attribute arguments, module source)` of each exported module.
pub fn plants() -> Vec<(String, &'static str)> {
    const ALL: &str = "sblf, quadratic, tan, universal";
    vec![
        (
            format!("laws(unified, tee2009(p = 2), {ALL})"),
            blf_test_support::ex1!(source),
        ),
        (
            format!("laws(unified(kappa_tilde = tight), tee2009(p = 4), {ALL})"),
            blf_test_support::ex2!(source),
        ),
        (
            format!("laws(unified, tee2009(p = 8), {ALL})"),
            blf_test_support::family!(source family8, order = 8),
        ),
        (
            format!("laws(unified, tee2009(p = 2), {ALL}), scalar = f32"),
            blf_test_support::ex1!(source ex1_f32: f32),
        ),
        (
            format!("laws(unified, tee2009(p = 2), {ALL})"),
            blf_test_support::arm!(source),
        ),
        (
            format!("laws(unified, tee2009(p = 2), {ALL}), scalar = f32"),
            blf_test_support::arm!(source arm_f32: f32),
        ),
        (
            format!("laws(unified, tee2009(p = 2), {ALL})"),
            blf_test_support::arm_params!(source),
        ),
        (
            format!("laws(unified, tee2009(p = 2), {ALL}), scalar = f32"),
            blf_test_support::arm_params!(source arm_params_f32: f32),
        ),
        (
            format!("laws(unified, tee2009(p = 2), {ALL}), adapt(d)"),
            blf_test_support::ex1_load!(source),
        ),
        (
            format!("laws(unified, tee2009(p = 2), {ALL}), adapt(d), scalar = f32"),
            blf_test_support::ex1_load!(source ex1_load_f32: f32),
        ),
        (
            format!("laws(unified, tee2009(p = 2), {ALL}), adapt(b, load)"),
            blf_test_support::dc_arm!(source),
        ),
        (
            format!("laws(unified, tee2009(p = 4), {ALL}), adapt(b, a)"),
            blf_test_support::adaptive3!(source),
        ),
        (
            format!("laws(unified, tee2009(p = 2), {ALL})"),
            blf_test_support::zoo!(source),
        ),
        (
            format!("laws(unified, tee2009(p = 2), {ALL}), scalar = f32"),
            blf_test_support::zoo!(source zoo_f32: f32),
        ),
        (
            format!("laws(unified, tee2009(p = 4), {ALL}), scalar = f32"),
            blf_test_support::ex2!(source ex2_f32: f32),
        ),
        // Barriers on the errors z2, z3 (the laws that carry them).
        (
            "laws(unified, sblf, universal), barrier(z2, z3)".into(),
            blf_test_support::ex2!(source ex2_barriers: f64),
        ),
        (
            "laws(unified(kappa_tilde = tight), sblf, universal), barrier(z2)".into(),
            blf_test_support::zoo!(source zoo_barrier: f64),
        ),
        (
            "laws(unified, sblf, universal), barrier(z2), scalar = f32".into(),
            blf_test_support::ex1!(source ex1_barrier_f32: f32),
        ),
        // Moving bounds on z1, alone and with a barrier on z3.
        (
            "time_varying_bounds".into(),
            blf_test_support::zoo!(source zoo_moving: f64),
        ),
        (
            "time_varying_bounds, barrier(z3)".into(),
            blf_test_support::ex2!(source ex2_moving: f64),
        ),
        (
            "time_varying_bounds, barrier(z2), scalar = f32".into(),
            blf_test_support::ex1!(source ex1_moving_f32: f32),
        ),
    ]
}

/// Exports every plant to `dir` as NAME.h and NAME.c; returns the .c paths.
pub fn export_all(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut files = Vec::new();
    for (attr, source) in plants() {
        let text = format!("#[blf_controller({attr})]\n{source}");
        let file = syn::parse_file(&text).expect("plant source");
        let plant = &blf_codegen::plant_modules(&file)[0];
        let c = plant
            .export_c()
            .unwrap_or_else(|e| panic!("{}: {e}", plant.name()));
        std::fs::write(dir.join(format!("{}.h", plant.name())), c.header).expect("write .h");
        let path = dir.join(format!("{}.c", plant.name()));
        std::fs::write(&path, c.source).expect("write .c");
        files.push(path);
    }
    files
}
