//! `trisect schema NAME`: the shape of each JSON output as a JSON Schema (draft 2020-12),
//! built here beside the code that writes the outputs and checked against real output by
//! the tests (`tests/integration/schema.rs`). Objects are closed (`additionalProperties:
//! false`), so a field added without its schema fails those tests.

use clap::ValueEnum;
use serde_json::{Map, Value, json};

use crate::error::Result;
use crate::fmt::JSON_VERSION;

/// The JSON outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Output {
    /// `cast --format json`: one ray's report.
    Cast,
    /// `cast --rays FILE --format jsonl`: one line per ray.
    Rays,
    /// `inspect --format json`.
    Inspect,
    /// `script --format json|jsonl`: the viewer's state at each dump.
    Script,
}

/// `trisect schema`.
#[derive(Debug, clap::Args)]
pub struct SchemaArgs {
    /// Which output's schema to print.
    #[arg(value_enum)]
    pub output: Output,
}

/// Prints the schema.
pub fn run(args: SchemaArgs) -> Result<()> {
    let mut text = crate::safe::json_pretty(&schema(args.output));
    text.push('\n');
    super::print(&text)
}

/// The JSON Schema of `output`.
pub fn schema(output: Output) -> Value {
    let (title, body) = match output {
        Output::Cast => ("trisect cast --format json", cast()),
        Output::Rays => ("trisect cast --rays FILE --format jsonl (one line)", rays()),
        Output::Inspect => ("trisect inspect --format json", inspect()),
        Output::Script => ("trisect script --format json|jsonl (one dump)", script()),
    };
    let mut v = json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
    });
    if let (Value::Object(head), Value::Object(body)) = (&mut v, body) {
        head.extend(body);
    }
    v
}

/// A closed object: every key in `props` is required (a missing value is written as null,
/// never left out) and no other key is allowed.
fn object(props: &[(&str, Value)]) -> Value {
    let properties: Map<String, Value> = props.iter().map(|(k, v)| (k.to_string(), v.clone())).collect();
    let required: Vec<&str> = props.iter().map(|(k, _)| *k).collect();
    json!({"type": "object", "properties": properties, "required": required, "additionalProperties": false})
}

/// `v`, or null.
fn nullable(v: Value) -> Value {
    json!({"anyOf": [v, {"type": "null"}]})
}

fn number() -> Value {
    json!({"type": "number"})
}

/// A computed number: null when it is not finite (JSON has no infinities).
fn computed() -> Value {
    json!({"type": ["number", "null"]})
}

fn index() -> Value {
    json!({"type": "integer", "minimum": 0})
}

fn boolean() -> Value {
    json!({"type": "boolean"})
}

fn string() -> Value {
    json!({"type": "string"})
}

fn one_of(values: &[&str]) -> Value {
    json!({"enum": values})
}

fn array(items: Value) -> Value {
    json!({"type": "array", "items": items})
}

fn fixed(items: Value, n: usize) -> Value {
    json!({"type": "array", "items": items, "minItems": n, "maxItems": n})
}

fn vec3(item: Value) -> Value {
    fixed(item, 3)
}

fn version() -> Value {
    json!({"const": JSON_VERSION})
}

/// The four condition keys, each `item`.
fn per_condition(item: Value) -> Value {
    object(&[("beta", item.clone()), ("gamma", item.clone()), ("sum", item.clone()), ("t", item)])
}

/// The properties of `cast --format json` (also the base of a script dump).
fn cast_properties() -> Vec<(&'static str, Value)> {
    let matrix = fixed(vec3(computed()), 3);
    // A step: its operation, then the augmented matrix [A | b] after it.
    let step_common = |op: &str, own: Vec<(&'static str, Value)>| {
        let mut props = vec![("op", json!({"const": op}))];
        props.extend(own);
        props.extend([
            ("matrix", fixed(fixed(computed(), 4), 3)),
            ("labels", fixed(json!({"type": "integer", "minimum": 1, "maximum": 3}), 3)),
            ("text", string()),
        ]);
        object(&props)
    };
    let step = json!({"oneOf": [
        step_common("pivot", vec![("column", index()), ("row", index()), ("label", json!({"type": "integer", "minimum": 1})), ("value", computed())]),
        step_common("swap", vec![("column", index()), ("rows", fixed(index(), 2))]),
        step_common("eliminate", vec![("column", index()), ("target", index()), ("pivot_row", index()), ("multiplier", computed())]),
        step_common("back_substitute", vec![
            ("variable", one_of(&["beta", "gamma", "t"])), ("row", index()),
            ("numerator", computed()), ("pivot", computed()), ("value", computed()),
        ]),
        step_common("stop", vec![("column", index()), ("value", computed()), ("threshold", computed())]),
    ]});
    let triangle = object(&[
        ("index", index()),
        ("node", index()),
        ("mesh", index()),
        ("primitive", index()),
        ("instance", nullable(index())),
        ("local", index()),
        ("node_name", nullable(string())),
        ("mesh_name", nullable(string())),
        ("vertices", fixed(vec3(number()), 3)),
    ]);
    let system = object(&[
        ("A", matrix.clone()),
        ("b", vec3(computed())),
        ("det", computed()),
        ("det_relative", computed()),
        ("beta", computed()),
        ("gamma", computed()),
        ("t", computed()),
        ("alpha", computed()),
        ("singular", boolean()),
        ("status", one_of(&["regular", "grazing", "singular"])),
        ("reason", nullable(one_of(&["degenerate_triangle", "parallel_ray", "ray_in_plane"]))),
        ("digits_lost", computed()),
        ("condition", computed()),
        ("residual", computed()),
    ]);
    let conditions = object(&[
        ("beta", boolean()),
        ("gamma", boolean()),
        ("sum", boolean()),
        ("t", boolean()),
        ("values", per_condition(computed())),
        ("tolerances", per_condition(computed())),
        ("failed", nullable(one_of(&["beta", "gamma", "sum", "t", "unplaceable"]))),
    ]);
    let hit = object(&[("triangle", index()), ("t", number()), ("beta", number()), ("gamma", number())]);
    vec![
        ("version", version()),
        ("ray", object(&[("origin", vec3(number())), ("direction", vec3(number()))])),
        ("rules", one_of(&["standard", "assignment"])),
        ("hit", boolean()),
        ("focus_hidden", boolean()),
        ("triangle", nullable(triangle)),
        ("system", nullable(system)),
        ("conditions", nullable(conditions)),
        ("point", nullable(vec3(computed()))),
        ("point_barycentric", nullable(vec3(computed()))),
        ("closest", nullable(hit)),
        ("occluded_by", nullable(index())),
        ("verdict", string()),
        ("steps", array(step)),
    ]
}

fn cast() -> Value {
    object(&cast_properties())
}

fn rays() -> Value {
    object(&[
        ("version", version()),
        ("hit", boolean()),
        ("triangle", nullable(index())),
        ("t", nullable(number())),
        ("beta", nullable(number())),
        ("gamma", nullable(number())),
        ("point", nullable(vec3(number()))),
    ])
}

fn script() -> Value {
    let mut props = cast_properties();
    props.extend([
        ("frame", json!({"type": "integer", "minimum": 1})),
        (
            "camera",
            object(&[
                ("eye", vec3(number())),
                ("target", vec3(number())),
                ("fov", nullable(number())),
                ("view_along_ray", boolean()),
                ("gltf_camera", nullable(index())),
            ]),
        ),
        (
            "scene",
            object(&[
                ("name", string()),
                ("triangles", index()),
                ("index", nullable(index())),
                ("scenes", index()),
            ]),
        ),
        (
            "nodes",
            object(&[
                ("panel", boolean()),
                ("selected", index()),
                ("hit_node", nullable(index())),
                ("hidden", array(index())),
                ("through_hidden", nullable(index())),
            ]),
        ),
        ("size", fixed(json!({"type": "integer", "minimum": 1, "maximum": 65535}), 2)),
        ("animating", boolean()),
        ("ticks", index()),
        (
            "walkthrough",
            nullable(object(&[
                ("step", json!({"type": "integer", "minimum": 1})),
                ("steps", index()),
                ("title", nullable(string())),
            ])),
        ),
    ]);
    object(&props)
}

fn inspect() -> Value {
    let matrix = fixed(number(), 16);
    let node = object(&[
        ("index", index()),
        ("name", nullable(string())),
        ("mesh", nullable(index())),
        ("mesh_name", nullable(string())),
        ("primitives", nullable(index())),
        ("camera", nullable(index())),
        ("skin", nullable(index())),
        ("children", array(index())),
        ("in_scene", boolean()),
        ("depth", nullable(index())),
        ("parent", nullable(index())),
        ("triangles", index()),
        ("gpu_instances", nullable(index())),
        ("first_triangle", nullable(index())),
        ("subtree_triangles", index()),
        ("matrix", matrix.clone()),
        ("world", matrix),
        ("world_translation", vec3(number())),
        ("world_det", computed()),
        ("mirrored", boolean()),
    ]);
    let primitive = object(&[
        ("mode", string()),
        ("vertices", index()),
        ("indices", nullable(index())),
        ("index_type", nullable(string())),
        ("attributes", json!({"type": "object", "additionalProperties": {"type": "string"}})),
        ("targets", index()),
        ("triangles", index()),
        ("skipped", nullable(string())),
        ("declared_triangles", nullable(index())),
    ]);
    let mesh = object(&[
        ("index", index()),
        ("name", nullable(string())),
        ("weights", array(number())),
        ("primitives", array(primitive)),
    ]);
    let camera_common = |kind: &str, own: Vec<(&'static str, Value)>| {
        let mut props = vec![("type", json!({"const": kind}))];
        props.extend(own);
        props.extend([
            ("index", index()),
            ("name", nullable(string())),
            ("nodes", array(index())),
            ("node", nullable(index())),
            ("eye", nullable(vec3(number()))),
            ("forward", nullable(vec3(number()))),
            ("up", nullable(vec3(number()))),
        ]);
        object(&props)
    };
    let camera = json!({"oneOf": [
        camera_common("perspective", vec![
            ("yfov", number()), ("aspect_ratio", nullable(number())), ("znear", number()), ("zfar", nullable(number())),
        ]),
        camera_common("orthographic", vec![
            ("xmag", number()), ("ymag", number()), ("znear", number()), ("zfar", number()),
        ]),
    ]});
    object(&[
        ("version", version()),
        ("file", string()),
        ("generator", nullable(string())),
        ("triangles", index()),
        ("vertices", index()),
        ("bounds", nullable(object(&[("min", vec3(number())), ("max", vec3(number()))]))),
        ("scene", nullable(index())),
        ("roots", array(index())),
        ("order", array(index())),
        (
            "scenes",
            array(object(&[("index", index()), ("name", nullable(string())), ("nodes", array(index()))])),
        ),
        ("nodes", array(node)),
        ("meshes", array(mesh)),
        ("cameras", array(camera)),
        ("skins", index()),
        ("animations", index()),
        ("pose", string()),
        ("extensions_used", array(string())),
        ("extensions_required", array(string())),
        ("warnings", array(string())),
        (
            "materials",
            array(object(&[
                ("index", index()),
                ("name", nullable(string())),
                ("base_color", fixed(number(), 4)),
                ("textures", array(object(&[("slot", string()), ("texture", index())]))),
                ("alpha_mode", one_of(&["OPAQUE", "MASK", "BLEND"])),
                ("alpha_cutoff", nullable(number())),
                ("double_sided", boolean()),
            ])),
        ),
        (
            "textures",
            array(object(&[
                ("index", index()),
                ("name", nullable(string())),
                ("image", nullable(index())),
                ("sampler", nullable(index())),
            ])),
        ),
        (
            "images",
            array(object(&[
                ("index", index()),
                ("name", nullable(string())),
                ("mime_type", nullable(string())),
                ("stored", string()),
                ("bytes", nullable(index())),
                ("width", nullable(index())),
                ("height", nullable(index())),
            ])),
        ),
        (
            "samplers",
            array(object(&[
                ("index", index()),
                ("name", nullable(string())),
                ("mag_filter", nullable(string())),
                ("min_filter", nullable(string())),
                ("wrap_s", string()),
                ("wrap_t", string()),
            ])),
        ),
        (
            "animation_clips",
            array(object(&[
                ("index", index()),
                ("name", nullable(string())),
                ("channels", index()),
                ("duration", nullable(number())),
            ])),
        ),
        ("extensions", array(object(&[("name", string()), ("required", boolean()), ("trisect", string())]))),
    ])
}
