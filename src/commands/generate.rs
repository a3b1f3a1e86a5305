//! `trisect gen`: a generated scene written as `.glb` or `.gltf`.

use std::path::PathBuf;

use clap::ValueEnum;

use crate::error::{Error, Result};
use crate::generate::{self, Container, GenKind};

/// Kinds of generated scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GenKindArg {
    /// The assignment triangle.
    Assignment,
    /// One triangle with the vertices given by --vertices.
    Triangle,
    /// Two triangles sharing an edge.
    SharedEdge,
    /// A closed unit cube, 12 triangles.
    Cube,
    /// A closed icosphere: 20·4^s triangles (s = 8 gives 1,310,720).
    Icosphere,
    /// A heightfield grid: 2·cells² triangles.
    Terrain,
    /// Independent small triangles in the unit cube.
    Soup,
    /// A node hierarchy with shared meshes, TRS and matrix nodes, a mirror.
    Nested,
}

/// `trisect gen`.
#[derive(Debug, clap::Args)]
pub struct GenArgs {
    /// What to generate.
    #[arg(value_enum)]
    pub kind: GenKindArg,
    /// Output file: .glb, or .gltf (buffer embedded as a data: URI).
    #[arg(long, value_name = "PATH")]
    pub out: PathBuf,
    /// A triangle's vertices a, b, c: three X,Y,Z separated by spaces or semicolons
    /// (fractions allowed), e.g. "0,0,0 2,1,0 1,3,1". Stored as f32, as glTF does.
    #[arg(long, value_name = "A B C", allow_hyphen_values = true)]
    pub vertices: Option<String>,
    /// Icosphere subdivisions.
    #[arg(long, default_value_t = 3)]
    pub subdivisions: u32,
    /// Icosphere radius.
    #[arg(long, default_value_t = 1.0)]
    pub radius: f64,
    /// Terrain cells per side.
    #[arg(long, default_value_t = 1000)]
    pub cells: u32,
    /// Terrain extent (side length).
    #[arg(long, default_value_t = 10.0)]
    pub extent: f64,
    /// Soup triangle count.
    #[arg(long, default_value_t = 1_000_000)]
    pub count: u32,
    /// Soup triangle size (edge length scale). `--size` is script's COLSxROWS: here it is
    /// refused with a pointer to this option.
    #[arg(long, value_name = "LENGTH", default_value_t = 0.01)]
    pub triangle_size: f64,
    /// Refused: see --triangle-size.
    #[arg(long, hide = true, value_name = "LENGTH", allow_hyphen_values = true)]
    pub size: Option<String>,
    /// Seed for terrain and soup.
    #[arg(long, default_value_t = 20240601)]
    pub seed: u64,
    /// Write the buffer as a separate .bin next to a .gltf.
    #[arg(long)]
    pub separate_bin: bool,
    /// Replace the output file(s) if they exist (otherwise an existing file is an error).
    #[arg(long)]
    pub force: bool,
}

/// Runs `gen`.
pub fn run(args: GenArgs, ctx: &super::Context) -> Result<()> {
    if args.size.is_some() {
        return Err(Error::Usage(
            "gen: --size is script's terminal size (COLSxROWS); a soup's triangle size is --triangle-size"
                .into(),
        ));
    }
    let kind = match args.kind {
        GenKindArg::Assignment => GenKind::Assignment,
        GenKindArg::Triangle => {
            let text = args.vertices.as_deref().ok_or_else(|| {
                Error::Usage("gen triangle: give the vertices, e.g. --vertices \"0,0,0 2,1,0 1,3,1\"".into())
            })?;
            let parts: Vec<&str> = text.split([' ', ';']).filter(|p| !p.trim().is_empty()).collect();
            if parts.len() != 3 {
                return Err(Error::Usage(format!(
                    "--vertices: expected three vectors a b c, got {} in '{}'",
                    parts.len(),
                    crate::safe::safe(text)
                )));
            }
            let mut vertices = [[0.0; 3]; 3];
            for ((slot, part), name) in vertices.iter_mut().zip(&parts).zip(["a", "b", "c"]) {
                let v = crate::geom::parse::parse_vec3(part, &format!("--vertices {name}"))
                    .map_err(|e| Error::Usage(crate::safe::safe(&e).to_string()))?;
                *slot = v.to_array();
            }
            GenKind::Triangle { vertices }
        }
        GenKindArg::SharedEdge => GenKind::SharedEdge,
        GenKindArg::Cube => GenKind::Cube,
        GenKindArg::Icosphere => GenKind::Icosphere { subdivisions: args.subdivisions, radius: args.radius },
        GenKindArg::Terrain => GenKind::Terrain { cells: args.cells, extent: args.extent, seed: args.seed },
        GenKindArg::Soup => GenKind::Soup { count: args.count, size: args.triangle_size, seed: args.seed },
        GenKindArg::Nested => GenKind::Nested,
    };
    let container = match Container::from_path(&args.out).map_err(|e| Error::Usage(e.to_string()))? {
        Container::GltfEmbedded if args.separate_bin => Container::GltfSeparate,
        c => c,
    };
    let scene = generate::generate(&kind).map_err(|e| Error::Usage(e.to_string()))?;
    let write = if args.force { generate::write } else { generate::write_new };
    let summary = write(&scene, &args.out, container).map_err(|e| match e {
        generate::GenError::Exists { .. } => Error::Usage(format!("--out: {e}")),
        generate::GenError::Io { source, .. } => Error::io(args.out.display(), source),
        e => Error::Usage(e.to_string()),
    })?;
    ctx.note(format_args!(
        "wrote {}: {} triangles and {} vertices in its meshes (instances not counted), {} bytes",
        crate::safe::safe(&args.out.display().to_string()),
        summary.triangles,
        summary.vertices,
        summary.bytes
    ));
    Ok(())
}
