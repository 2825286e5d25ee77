//! `custom_wgsl` (spec section 10): the function is validated by naga on its own, its errors
//! located inside the document's string; the CPU evaluator interprets it.

use matgraph_codegen::{Options, build};
use matgraph_graph::eval::Value;

fn custom(body: &str, inputs: &str) -> String {
    format!(
        r#"{{ "matgraph": 1, "nodes": {{
  "f": {{ "op": "custom_wgsl", "inputs": {inputs}, "outputs": {{ "out": "float" }},
         "body": {body:?}, "in": {{ "x": 0.5 }} }},
  "out": {{ "op": "surface_output", "lighting": "unlit", "in": {{ "alpha": "f" }} }} }} }}"#
    )
}

#[test]
fn the_cpu_interpreter_runs_a_body() {
    let text = custom(
        "let k = x * 2.0;\nreturn floor(k * 3.0) / 3.0;",
        r#"{ "x": "float" }"#,
    );
    let (r, d) = build(&text, &Options::default());
    let (m, _) = r.unwrap_or_else(|| panic!("{}", d.render("t.json", &text)));
    let f = m
        .module()
        .exprs
        .iter()
        .find_map(|e| match &e.op {
            matgraph_graph::ir::Op::Custom(f, _) => Some(f.clone()),
            _ => None,
        })
        .expect("a call");
    assert_eq!(f.cpu_blocker(), None);
    let v = f.eval(&[Value::from_slice(&[0.5])]);
    assert_eq!(v.as_slice(), [1.0]);
}
