//! FMU export: one law of the C export as an FMI 2.0 co-simulation slave,
//! its `modelDescription.xml` and the C wrapper (`fmu.c`) that maps the FMI
//! variables onto the C law's arguments. The wrapper computes the outputs
//! from the current inputs and parameters whenever they are read; an
//! adaptive law's estimate θ̂ is the slave's state, advanced by explicit
//! Euler at each communication step (what firmware does between samples).

use std::fmt::Write;

use crate::attr::{LawKind, Scalar};
use crate::design::Law;

/// The two files of an FMU besides the exported C.
pub(crate) struct Files {
    pub model_description: String,
    pub wrapper: String,
}

/// Everything the FMU needs.
pub(crate) struct FmuPlan<'a> {
    pub name: &'a str,
    pub order: usize,
    pub scalar: Scalar,
    pub kind: LawKind,
    pub law: &'a Law,
    pub params: Option<&'a [proc_macro2::Ident]>,
    pub unknowns: usize,
    pub version: &'a str,
}

#[derive(Clone, Copy, PartialEq)]
enum Causality {
    Input,
    Parameter,
    Output,
}

/// A Real variable of the FMU: its name, causality, start value, description.
struct Var {
    name: String,
    causality: Causality,
    start: f64,
    description: String,
}

impl FmuPlan<'_> {
    fn t(&self) -> &'static str {
        self.scalar.c_type()
    }

    /// The barrier steps with fixed bounds.
    fn fixed(&self) -> &[usize] {
        self.law.constant_barriers()
    }

    /// The Real variables in value-reference order.
    fn variables(&self) -> Vec<Var> {
        let n = self.order;
        let mut v = Vec::new();
        let mut push = |name: String, causality, start, description: String| {
            v.push(Var {
                name,
                causality,
                start,
                description,
            });
        };
        for i in 1..=n {
            push(
                format!("x{i}"),
                Causality::Input,
                0.0,
                format!("the state x{i}"),
            );
        }
        push(
            "yd".into(),
            Causality::Input,
            0.0,
            "the reference y_d".into(),
        );
        for m in 1..=n {
            push(
                format!("yd_d{m}"),
                Causality::Input,
                0.0,
                format!("derivative {m} of y_d"),
            );
        }
        if self.law.moving {
            for bound in ["ka", "kb"] {
                push(
                    bound.into(),
                    Causality::Input,
                    1.0,
                    format!("z1's moving bound {bound} (> 0)"),
                );
                for m in 1..=n {
                    push(
                        format!("{bound}_d{m}"),
                        Causality::Input,
                        0.0,
                        format!("derivative {m} of {bound}"),
                    );
                }
            }
        }
        for i in 1..=n {
            push(
                format!("kappa{i}"),
                Causality::Parameter,
                1.0,
                format!("the gain kappa{i} (> 0)"),
            );
        }
        for &i in self.fixed() {
            let suffix = if i == 1 { String::new() } else { i.to_string() };
            for (bound, side) in [("ka", "lower"), ("kb", "upper")] {
                push(
                    format!("{bound}{suffix}"),
                    Causality::Parameter,
                    1.0,
                    format!("the {side} barrier distance of z{i} (> 0)"),
                );
            }
        }
        for f in self.params.unwrap_or(&[]) {
            let name = syn::ext::IdentExt::unraw(f).to_string();
            push(
                name.clone(),
                Causality::Parameter,
                1.0,
                format!("the plant parameter {name} (Params)"),
            );
        }
        for q in 1..=self.unknowns {
            push(
                format!("gamma{q}"),
                Causality::Parameter,
                1.0,
                format!("the adaptation gain gamma{q} (> 0)"),
            );
        }
        for q in 1..=self.unknowns {
            push(
                format!("theta_hat{q}_start"),
                Causality::Parameter,
                0.0,
                format!("the estimate theta_hat{q} at the start"),
            );
        }
        push(
            "u".into(),
            Causality::Output,
            0.0,
            "the control input".into(),
        );
        for i in 1..=n {
            push(
                format!("z{i}"),
                Causality::Output,
                0.0,
                format!("the error z{i}"),
            );
        }
        push(
            "v".into(),
            Causality::Output,
            0.0,
            "the Lyapunov function V_n".into(),
        );
        push(
            "v_dot".into(),
            Causality::Output,
            0.0,
            "its time derivative along the closed loop".into(),
        );
        for q in 1..=self.unknowns {
            push(
                format!("theta_hat{q}"),
                Causality::Output,
                0.0,
                format!("the estimate theta_hat{q} (the slave's state)"),
            );
            push(
                format!("theta_hat_dot{q}"),
                Causality::Output,
                0.0,
                "its rate Gamma tau_n at this point".to_string(),
            );
        }
        v
    }

    /// The files; or a parameter whose name another variable has.
    pub fn files(&self) -> syn::Result<Files> {
        let vars = self.variables();
        let mut errors: Option<syn::Error> = None;
        for f in self.params.unwrap_or(&[]) {
            let name = syn::ext::IdentExt::unraw(f).to_string();
            if vars.iter().filter(|v| v.name == name).count() > 1 || name == "status" {
                let e = syn::Error::new_spanned(
                    f,
                    format!(
                        "a parameter named `{name}` would share its FMU variable name with one of the law's: rename the field"
                    ),
                );
                match &mut errors {
                    Some(all) => all.combine(e),
                    None => errors = Some(e),
                }
            }
        }
        if let Some(e) = errors {
            return Err(e);
        }
        let guid = self.guid(&vars);
        Ok(Files {
            model_description: self.model_description(&vars, &guid),
            wrapper: self.wrapper(&vars, &guid),
        })
    }

    /// A GUID that changes with the variables and the law.
    fn guid(&self, vars: &[Var]) -> String {
        // FNV-1a, 128 bits as two 64-bit lanes of different offsets.
        let mut text = format!(
            "{} {} {} {}",
            self.name,
            self.kind.attr_name(),
            self.t(),
            self.version
        );
        for v in vars {
            let _ = write!(text, " {}", v.name);
        }
        let fnv = |offset: u64| {
            text.bytes().fold(offset, |h, b| {
                (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
            })
        };
        let (a, b) = (fnv(0xcbf2_9ce4_8422_2325), fnv(0x6c62_272e_07bb_0142));
        format!(
            "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
            a >> 32,
            (a >> 16) & 0xffff,
            a & 0xffff,
            b >> 48,
            b & 0xffff_ffff_ffff
        )
    }

    fn law_name(&self) -> String {
        super::c::law_name(self.kind)
    }

    fn model_description(&self, vars: &[Var], guid: &str) -> String {
        let name = self.name;
        let mut xml = format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
             <fmiModelDescription fmiVersion=\"2.0\" modelName=\"{name}\" guid=\"{guid}\"\n  \
             description=\"The {law} barrier-Lyapunov law of the plant module {name} (order {n})\"\n  \
             generationTool=\"blf {version}\" variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">\n  \
             <CoSimulation modelIdentifier=\"{name}\" canHandleVariableCommunicationStepSize=\"true\"\n    \
             canNotUseMemoryManagementFunctions=\"false\" canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\">\n    \
             <SourceFiles>\n      <File name=\"fmu.c\"/>\n      <File name=\"{name}.c\"/>\n    </SourceFiles>\n  \
             </CoSimulation>\n  <LogCategories>\n    <Category name=\"logStatusWarning\" description=\"a call of the law that failed: its status and why\"/>\n    \
             <Category name=\"logStatusError\" description=\"a call of the FMI API that failed\"/>\n  </LogCategories>\n  \
             <ModelVariables>\n",
            law = self.law_name(),
            n = self.order,
            version = self.version,
        );
        let mut outputs = Vec::new();
        for (vr, v) in vars.iter().enumerate() {
            let (causality, variability, initial, start) = match v.causality {
                Causality::Input => (
                    "input",
                    "continuous",
                    "",
                    format!(" start=\"{:?}\"", v.start),
                ),
                Causality::Parameter => (
                    "parameter",
                    "tunable",
                    "",
                    format!(" start=\"{:?}\"", v.start),
                ),
                Causality::Output => {
                    outputs.push(vr + 1);
                    (
                        "output",
                        "continuous",
                        " initial=\"calculated\"",
                        String::new(),
                    )
                }
            };
            let _ = writeln!(
                xml,
                "    <ScalarVariable name=\"{}\" valueReference=\"{vr}\" causality=\"{causality}\" variability=\"{variability}\"{initial} description=\"{}\">\n      <Real{start}/>\n    </ScalarVariable>",
                v.name, v.description
            );
        }
        outputs.push(vars.len() + 1);
        let _ = write!(
            xml,
            "    <ScalarVariable name=\"status\" valueReference=\"0\" causality=\"output\" variability=\"discrete\" initial=\"calculated\" description=\"the C law's status: 0, or the first check that failed (enum {name}_status)\">\n      <Integer/>\n    </ScalarVariable>\n  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n"
        );
        for k in &outputs {
            let _ = writeln!(xml, "      <Unknown index=\"{k}\"/>");
        }
        xml += "    </Outputs>\n    <InitialUnknowns>\n";
        for k in &outputs {
            let _ = writeln!(xml, "      <Unknown index=\"{k}\"/>");
        }
        xml += "    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n";
        xml
    }

    /// `fmu.c`.
    fn wrapper(&self, vars: &[Var], guid: &str) -> String {
        let (n, q, t, name) = (self.order, self.unknowns, self.t(), self.name);
        let law = format!("{name}_{}", self.law_name());
        let vr = |var: &str| {
            vars.iter()
                .position(|v| v.name == var)
                .expect("a variable of the FMU")
        };
        let real = |var: &str| format!("({t})m->r[{}]", vr(var));
        let mut c = format!(
            "/* Generated by `blf export --lang fmu` with blf {version}: the {law} law of {name}.h as an\n   \
             FMI 2.0 co-simulation slave. Do not edit: change the plant and export again. */\n\n\
             #include <stdarg.h>\n#include <stdio.h>\n#include <stdlib.h>\n#include <string.h>\n\n#include \"{name}.h\"\n\n",
            version = self.version
        );
        c += FMI2_TYPES;
        let _ = writeln!(c, "#define GUID \"{guid}\"\n#define REALS {}\n", vars.len());
        // Arguments of the C law from the variables.
        let mut args = Vec::new();
        let mut locals = String::new();
        let list =
            |names: Vec<String>| names.iter().map(|s| real(s)).collect::<Vec<_>>().join(", ");
        let _ = writeln!(
            locals,
            "    const {t} kappa[{n}] = {{{}}};",
            list((1..=n).map(|i| format!("kappa{i}")).collect())
        );
        args.push("kappa".to_string());
        if self.law.moving {
            for bound in ["ka", "kb"] {
                let mut names = vec![bound.to_string()];
                names.extend((1..=n).map(|m| format!("{bound}_d{m}")));
                let _ = writeln!(
                    locals,
                    "    const {t} {bound}_t[{}] = {{{}}};",
                    n + 1,
                    list(names)
                );
                args.push(format!("{bound}_t"));
            }
        }
        let fixed = self.fixed();
        match (self.law.moving, fixed.len()) {
            (_, 0) => {}
            (false, 1) => args.extend([real("ka"), real("kb")]),
            (_, k) => {
                let pairs: Vec<String> = fixed
                    .iter()
                    .map(|&i| {
                        let s = if i == 1 { String::new() } else { i.to_string() };
                        format!(
                            "{{{}, {}}}",
                            real(&format!("ka{s}")),
                            real(&format!("kb{s}"))
                        )
                    })
                    .collect();
                let _ = writeln!(
                    locals,
                    "    const {t} bounds[{k}][2] = {{{}}};",
                    pairs.join(", ")
                );
                args.push("bounds".into());
            }
        }
        if let Some(fields) = self.params {
            let inits: Vec<String> = fields
                .iter()
                .map(|f| real(&syn::ext::IdentExt::unraw(f).to_string()))
                .collect();
            let _ = writeln!(
                locals,
                "    const {name}_params params = {{{}}};",
                inits.join(", ")
            );
            args.push("&params".into());
        }
        if q > 0 {
            let _ = writeln!(
                locals,
                "    const {t} gamma[{q}] = {{{}}};",
                list((1..=q).map(|k| format!("gamma{k}")).collect())
            );
            args.push("gamma".into());
        }
        let _ = writeln!(
            locals,
            "    const {t} x[{n}] = {{{}}};",
            list((1..=n).map(|i| format!("x{i}")).collect())
        );
        args.push("x".into());
        if q > 0 {
            let thetas: Vec<String> = (0..q).map(|k| format!("({t})m->theta_hat[{k}]")).collect();
            let _ = writeln!(
                locals,
                "    const {t} theta_hat[{q}] = {{{}}};",
                thetas.join(", ")
            );
            args.push("theta_hat".into());
        }
        let mut yd = vec!["yd".to_string()];
        yd.extend((1..=n).map(|m| format!("yd_d{m}")));
        let _ = writeln!(locals, "    const {t} yd[{}] = {{{}}};", n + 1, list(yd));
        args.push("yd".into());
        args.push("out".into());
        let theta_state = if q > 0 {
            format!("    double theta_hat[{q}];\n    double theta_hat_dot[{q}];\n")
        } else {
            String::new()
        };
        let _ = write!(
            c,
            "typedef struct {{\n    fmi2CallbackFunctions cb;\n    char *instance_name;\n    int logging;\n    \
             /* The Real variables by value reference. */\n    double r[REALS];\n{theta_state}    \
             int status;\n    /* The outputs are stale: an input or parameter changed. */\n    int dirty;\n    double time;\n}} Instance;\n\n"
        );
        c += LOG;
        // The law at the current variables.
        let mut copy = format!("        m->r[{}] = (double)out->u;\n", vr("u"));
        for i in 1..=n {
            let _ = writeln!(
                copy,
                "        m->r[{}] = (double)out->z[{}];",
                vr(&format!("z{i}")),
                i - 1
            );
        }
        let _ = writeln!(copy, "        m->r[{}] = (double)out->v;", vr("v"));
        let _ = writeln!(copy, "        m->r[{}] = (double)out->v_dot;", vr("v_dot"));
        for k in 1..=q {
            let _ = writeln!(
                copy,
                "        m->theta_hat_dot[{j}] = (double)out->theta_hat_dot[{j}];\n        m->r[{}] = m->theta_hat_dot[{j}];",
                vr(&format!("theta_hat_dot{k}")),
                j = k - 1
            );
        }
        let mut theta_out = String::new();
        for k in 1..=q {
            let _ = writeln!(
                theta_out,
                "    m->r[{}] = m->theta_hat[{}];",
                vr(&format!("theta_hat{k}")),
                k - 1
            );
        }
        let _ = write!(
            c,
            "/* The law at the current inputs, parameters and estimate: the outputs, or\n   \
             the status of the first failed check (the outputs then keep their values). */\n\
             static void update(Instance *m) {{\n    {name}_output result;\n    {name}_output *out = &result;\n{locals}    \
             int status;\n    if (!m->dirty) return;\n    m->dirty = 0;\n{theta_out}    \
             status = {law}_control({args});\n    if (status == 0) {{\n{copy}    }} else if (status != m->status) {{\n        \
             log_message(m, fmi2Warning, \"logStatusWarning\", \"{law}_control returned status %d at t = %.17g\", status, m->time);\n    }}\n    \
             m->status = status;\n}}\n\n",
            args = args.join(", "),
        );
        // Start values and the API.
        let starts: Vec<String> = vars.iter().map(|v| format!("{:?}", v.start)).collect();
        let _ = writeln!(
            c,
            "static const double START[REALS] = {{{}}};\n",
            starts.join(", ")
        );
        let outputs_from = vr("u");
        let theta_start = if q > 0 {
            let mut s = String::new();
            for k in 1..=q {
                let _ = writeln!(
                    s,
                    "    m->theta_hat[{}] = m->r[{}];",
                    k - 1,
                    vr(&format!("theta_hat{k}_start"))
                );
            }
            s
        } else {
            String::new()
        };
        let step = if q > 0 {
            format!(
                "    update(m);\n    if (m->status == 0) {{\n        int k;\n        for (k = 0; k < {q}; k++) m->theta_hat[k] += h * m->theta_hat_dot[k];\n        m->dirty = 1;\n    }}\n"
            )
        } else {
            String::new()
        };
        c += &API
            .replace("@OUTPUTS_FROM@", &outputs_from.to_string())
            .replace("@THETA_START@", &theta_start)
            .replace("@STEP@", &step);
        c
    }
}

/// The FMI 2.0 types and the export macro (the standard's headers
/// declare the same; the sources need none of them).
const FMI2_TYPES: &str = r#"/* FMI 2.0 types, as fmi2TypesPlatform.h and fmi2FunctionTypes.h declare them. */
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
#define fmi2True 1
#define fmi2False 0
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated } fmi2StatusKind;
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#if defined(_WIN32)
#define FMI2_EXPORT __declspec(dllexport)
#else
#define FMI2_EXPORT __attribute__((visibility("default")))
#endif

"#;

const LOG: &str = r#"static void log_message(Instance *m, fmi2Status status, fmi2String category, const char *format, ...) {
    char text[512];
    va_list args;
    if (!m->cb.logger || (!m->logging && status == fmi2OK)) return;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    m->cb.logger(m->cb.componentEnvironment, m->instance_name, status, category, "%s", text);
}

"#;

/// The FMI functions; `@OUTPUTS_FROM@` is the first output's value
/// reference, `@THETA_START@` sets θ̂ from its start parameters,
/// `@STEP@` advances it.
const API: &str = r#"static fmi2Status refuse(Instance *m, const char *what) {
    log_message(m, fmi2Error, "logStatusError", "%s", what);
    return fmi2Error;
}

FMI2_EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
FMI2_EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String categories[]) {
    (void)n;
    (void)categories;
    ((Instance *)c)->logging = on;
    return fmi2OK;
}

FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String instance_name, fmi2Type type, fmi2String guid,
    fmi2String resources, const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Instance *m;
    size_t length;
    (void)resources;
    (void)visible;
    if (!cb || !instance_name || type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) {
        if (cb && cb->logger) {
            cb->logger(cb->componentEnvironment, instance_name ? instance_name : "?", fmi2Error, "logStatusError",
                "%s", type != fmi2CoSimulation ? "this FMU is for co-simulation only" : "wrong GUID: not this FMU's modelDescription.xml");
        }
        return NULL;
    }
    m = cb->allocateMemory ? (Instance *)cb->allocateMemory(1, sizeof(Instance)) : (Instance *)calloc(1, sizeof(Instance));
    if (!m) return NULL;
    length = strlen(instance_name) + 1;
    m->instance_name = cb->allocateMemory ? (char *)cb->allocateMemory(length, 1) : (char *)calloc(length, 1);
    if (!m->instance_name) {
        if (cb->freeMemory) cb->freeMemory(m); else free(m);
        return NULL;
    }
    memcpy(m->instance_name, instance_name, length);
    m->cb = *cb;
    m->logging = logging;
    memcpy(m->r, START, sizeof START);
@THETA_START@    m->dirty = 1;
    return m;
}

FMI2_EXPORT void fmi2FreeInstance(fmi2Component c) {
    Instance *m = (Instance *)c;
    if (!m) return;
    if (m->cb.freeMemory) {
        m->cb.freeMemory(m->instance_name);
        m->cb.freeMemory(m);
    } else {
        free(m->instance_name);
        free(m);
    }
}

FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined, fmi2Real tolerance,
    fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop) {
    (void)tolerance_defined;
    (void)tolerance;
    (void)stop_defined;
    (void)stop;
    ((Instance *)c)->time = start;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *m = (Instance *)c;
@THETA_START@    m->dirty = 1;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    Instance *m = (Instance *)c;
    memcpy(m->r, START, sizeof START);
@THETA_START@    m->status = 0;
    m->dirty = 1;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Instance *m = (Instance *)c;
    size_t k;
    for (k = 0; k < n; k++) {
        if (vr[k] >= REALS) return refuse(m, "fmi2GetReal: no Real variable has this value reference");
    }
    update(m);
    for (k = 0; k < n; k++) value[k] = m->r[vr[k]];
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Instance *m = (Instance *)c;
    size_t k;
    for (k = 0; k < n; k++) {
        if (vr[k] >= @OUTPUTS_FROM@) return refuse(m, "fmi2SetReal: only inputs and parameters can be set");
    }
    for (k = 0; k < n; k++) m->r[vr[k]] = value[k];
    m->dirty = 1;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer value[]) {
    Instance *m = (Instance *)c;
    size_t k;
    update(m);
    for (k = 0; k < n; k++) {
        if (vr[k] != 0) return refuse(m, "fmi2GetInteger: the only Integer variable is status (0)");
        value[k] = m->status;
    }
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer value[]) {
    (void)vr;
    (void)value;
    return n == 0 ? fmi2OK : refuse((Instance *)c, "fmi2SetInteger: status is an output");
}

FMI2_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean value[]) {
    (void)vr;
    (void)value;
    return n == 0 ? fmi2OK : refuse((Instance *)c, "fmi2GetBoolean: the FMU has no Boolean variable");
}

FMI2_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean value[]) {
    (void)vr;
    (void)value;
    return n == 0 ? fmi2OK : refuse((Instance *)c, "fmi2SetBoolean: the FMU has no Boolean variable");
}

FMI2_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String value[]) {
    (void)vr;
    (void)value;
    return n == 0 ? fmi2OK : refuse((Instance *)c, "fmi2GetString: the FMU has no String variable");
}

FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String value[]) {
    (void)vr;
    (void)value;
    return n == 0 ? fmi2OK : refuse((Instance *)c, "fmi2SetString: the FMU has no String variable");
}

FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    (void)state;
    return refuse((Instance *)c, "fmi2GetFMUstate: not supported (canGetAndSetFMUstate is false)");
}

FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    (void)state;
    return refuse((Instance *)c, "fmi2SetFMUstate: not supported (canGetAndSetFMUstate is false)");
}

FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    (void)state;
    return refuse((Instance *)c, "fmi2FreeFMUstate: not supported (canGetAndSetFMUstate is false)");
}

FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    (void)state;
    (void)size;
    return refuse((Instance *)c, "fmi2SerializedFMUstateSize: not supported");
}

FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
    (void)state;
    (void)bytes;
    (void)size;
    return refuse((Instance *)c, "fmi2SerializeFMUstate: not supported");
}

FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state) {
    (void)bytes;
    (void)size;
    (void)state;
    return refuse((Instance *)c, "fmi2DeSerializeFMUstate: not supported");
}

FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknowns[], size_t nu,
    const fmi2ValueReference knowns[], size_t nk, const fmi2Real dv_known[], fmi2Real dv_unknown[]) {
    (void)unknowns;
    (void)nu;
    (void)knowns;
    (void)nk;
    (void)dv_known;
    (void)dv_unknown;
    return refuse((Instance *)c, "fmi2GetDirectionalDerivative: not supported");
}

FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
    const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr;
    (void)order;
    (void)value;
    return n == 0 ? fmi2OK : refuse((Instance *)c, "fmi2SetRealInputDerivatives: not supported");
}

FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
    const fmi2Integer order[], fmi2Real value[]) {
    (void)vr;
    (void)order;
    (void)value;
    return n == 0 ? fmi2OK : refuse((Instance *)c, "fmi2GetRealOutputDerivatives: not supported");
}

/* One communication step: the inputs stay as set over [t, t + h]. */
FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior_state) {
    Instance *m = (Instance *)c;
    (void)no_prior_state;
    if (!(h >= 0.0)) return refuse(m, "fmi2DoStep: the step size must be >= 0");
    m->time = t;
@STEP@    m->time = t + h;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) { return refuse((Instance *)c, "fmi2CancelStep: steps never pend"); }

FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s;
    (void)value;
    return refuse((Instance *)c, "fmi2GetStatus: steps never pend");
}

FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    if (s != fmi2LastSuccessfulTime) return refuse((Instance *)c, "fmi2GetRealStatus: only fmi2LastSuccessfulTime");
    *value = ((Instance *)c)->time;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s;
    (void)value;
    return refuse((Instance *)c, "fmi2GetIntegerStatus: no integer status");
}

FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    if (s != fmi2Terminated) return refuse((Instance *)c, "fmi2GetBooleanStatus: only fmi2Terminated");
    *value = fmi2False;
    return fmi2OK;
}

FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s;
    (void)value;
    return refuse((Instance *)c, "fmi2GetStringStatus: no string status");
}
"#;
