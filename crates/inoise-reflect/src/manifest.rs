//! The kernel catalogue and the manifest, as data. The catalogue
//! (`glsl/kernels/catalogue.toml`) is the one hand-written place that says what each module
//! is; `cargo xtask shaders` builds every entry and writes `spirv/manifest.json`, which is the
//! entry plus what the build measured (hashes, tool version) and reflected (the interface).
//! [`conforms`] is the rule that ties the two together: the xtask refuses a build whose SPIR-V
//! does not have the interface its entry's kind promises, and `inoise check` refuses to load
//! such a manifest.

use inoise_shaders::{Check, GridFn, Input, Interface, Kind, PointFn, SpecValue, Tables, Workgroup};
use serde::{Deserialize, Serialize};

/// One module of the catalogue. (Unknown keys cannot be refused by serde here, because the
/// manifest flattens this struct; the xtask's catalogue reader refuses them.)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CatalogueEntry {
    /// Module name: `spirv/<name>.spv`.
    pub name: String,
    /// Kernel source under `glsl/kernels/`.
    pub source: String,
    /// The `-D` defines the typed fields do not imply, in order (the TOML and JSON key is
    /// `defines`); [`CatalogueEntry::defines`] adds the ones that `tables`, `kind` and
    /// `workgroup` imply.
    #[serde(default, rename = "defines")]
    pub extra_defines: Vec<String>,
    /// What it computes and how its points arrive.
    pub kind: Kind,
    /// Where it reads its tables from.
    pub tables: Tables,
    /// How it is checked.
    pub check: Check,
    /// Whether `inoise bench` times it.
    pub timed: bool,
    /// A workgroup size the harness raises per device: which specialization constant sets
    /// `local_size_x` and the size to raise it to (`workgroup = { size_id = N, preferred = S }`,
    /// which defines `INOISE_POINT_LOCAL_SIZE_ID=N`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub workgroup: Option<Workgroup>,
}

/// The most invocations a workgroup of a shipped module may have by default, and the most
/// workgroup memory it may declare: what Vulkan guarantees on every device
/// (`maxComputeWorkGroupInvocations` >= 128, `maxComputeSharedMemorySize` >= 16384).
pub const PORTABLE_INVOCATIONS: u32 = 128;
/// See [`PORTABLE_INVOCATIONS`].
pub const PORTABLE_WORKGROUP_MEMORY: u32 = 16384;

/// The define that makes `local_size_x` the specialization constant `N`
/// (`glsl/kernels/point.glsl`).
pub const LOCAL_SIZE_ID: &str = "INOISE_POINT_LOCAL_SIZE_ID";

/// Checks that a shipped module runs on every Vulkan device at its default size:
/// at most [`PORTABLE_INVOCATIONS`] invocations and [`PORTABLE_WORKGROUP_MEMORY`] bytes of
/// workgroup memory. (A user's module may need more; a device without it is then
/// `not supported`, not a failure.)
pub fn portable(i: &Interface) -> Result<(), String> {
    let invocations: u64 = i.local_size.iter().map(|&v| u64::from(v)).product();
    let mut p = Vec::new();
    if invocations > u64::from(PORTABLE_INVOCATIONS) {
        p.push(format!(
            "{invocations} invocations a workgroup (local size {:?}), more than the {PORTABLE_INVOCATIONS} every \
             Vulkan device runs: make local_size_x a specialization constant with a default of at most \
             {PORTABLE_INVOCATIONS} (catalogue `workgroup`)",
            i.local_size
        ));
    }
    if i.workgroup_memory > PORTABLE_WORKGROUP_MEMORY {
        p.push(format!(
            "{} bytes of shared memory, more than the {PORTABLE_WORKGROUP_MEMORY} every Vulkan device has",
            i.workgroup_memory
        ));
    }
    if p.is_empty() { Ok(()) } else { Err(p.join("; ")) }
}

/// The catalogue file: `[[module]]` entries, in manifest order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Catalogue {
    /// The modules.
    #[serde(rename = "module")]
    pub modules: Vec<CatalogueEntry>,
}

/// `spirv/manifest.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// What wrote it.
    pub generator: String,
    /// One entry per module, in catalogue order.
    pub modules: Vec<ModuleEntry>,
}

/// One module of the manifest: its catalogue entry, build facts and reflected interface.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModuleEntry {
    /// What the catalogue says.
    #[serde(flatten)]
    pub catalogue: CatalogueEntry,
    /// The `.spv`, relative to the tree root.
    pub file: String,
    /// Size of the `.spv` in bytes.
    pub size: usize,
    /// sha256 of the `.spv`.
    pub sha256: String,
    /// The source files that went in (the kernel first), with their hashes.
    pub sources: Vec<Source>,
    /// `glslangValidator --version`'s first line.
    pub glslang: String,
    /// The fixed glslang flags (the defines come on top).
    pub flags: Vec<String>,
    /// What reflection found.
    #[serde(flatten)]
    pub interface: Interface,
}

/// A source file that went into a module.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Source {
    /// Relative to the tree root.
    pub path: String,
    /// sha256 of its bytes.
    pub sha256: String,
}

/// sha256 of `bytes` as lowercase hex, as the manifest records it.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

impl ModuleEntry {
    /// The module's name.
    pub fn name(&self) -> &str {
        &self.catalogue.name
    }
}

const BUFFER: &str = "INOISE_TABLES_BUFFER";
const SHARED: &str = "INOISE_TABLES_SHARED";
const EXPANDED: &str = "INOISE_GRADIENT_EXPANDED";

impl CatalogueEntry {
    /// Every `-D` define the module is built with: [`extra_defines`](Self::extra_defines),
    /// then the ones the typed fields imply, in this order: `INOISE_GRADIENT_EXPANDED` for the
    /// expanded-gradient kinds, `INOISE_TABLES_BUFFER` for buffer and shared tables,
    /// `INOISE_TABLES_SHARED` for shared tables, `INOISE_POINT_LOCAL_SIZE_ID=N` for a
    /// `workgroup` with `size_id = N`.
    pub fn defines(&self) -> Vec<String> {
        let expanded = matches!(self.kind, Kind::Point(PointFn::NoiseExpanded) | Kind::Grid(GridFn::NoiseExpanded));
        let mut d = self.extra_defines.clone();
        d.extend(
            [(expanded, EXPANDED), (self.tables.buffer(), BUFFER), (self.tables == Tables::Shared, SHARED)]
                .into_iter()
                .filter(|(on, _)| *on)
                .map(|(_, name)| name.to_string()),
        );
        if let Some(w) = self.workgroup {
            d.push(format!("{LOCAL_SIZE_ID}={}", w.size_id));
        }
        d
    }

    /// Checks the entry against itself: no extra define restates what a typed field says
    /// (so each fact is said once), only per-point kernels are timed, and exactly the peers go
    /// unchecked.
    pub fn consistent(&self) -> Result<(), String> {
        let mut problems = Vec::new();
        for d in &self.extra_defines {
            let name = d.split('=').next().unwrap_or(d);
            let field = match name {
                BUFFER | SHARED => "tables",
                EXPANDED => "kind",
                LOCAL_SIZE_ID => "workgroup",
                _ => continue,
            };
            problems.push(format!("`{name}` follows from `{field}`: remove it from `defines`"));
        }
        if self.timed && matches!(self.kind, Kind::Grid(GridFn::Fractal) | Kind::Figure(_)) {
            problems
                .push(format!("kind {:?} is not per-point noise: `inoise bench` has no loop to time it", self.kind));
        }
        if (self.kind == Kind::Peer) != (self.check == Check::None) {
            problems.push(format!("kind {:?} with check {:?}: exactly the peers go unchecked", self.kind, self.check));
        }
        if problems.is_empty() { Ok(()) } else { Err(problems.join("; ")) }
    }
}

/// Checks that a reflected interface is the one `kind`, `tables` and `workgroup` promise
/// (`docs/SPEC.md` §12): input and output strides, the table buffer, push-constant members
/// and specialization constants (the kind's, plus `local_size_x` at `workgroup`'s id, whose
/// default is the local size, where the entry has one). Returns every problem found.
pub fn conforms(kind: Kind, tables: Tables, workgroup: Option<Workgroup>, i: &Interface) -> Result<(), String> {
    let mut p = Vec::new();
    if i.stage != "compute" {
        p.push(format!("stage is {}, want compute", i.stage));
    }
    if i.local_size[1] != 1 || i.local_size[2] != 1 {
        p.push(format!("local size {:?}, want (x, 1, 1)", i.local_size));
    }
    if let Some(b) = i.bindings.iter().find(|b| b.set != 0 || b.binding > 2) {
        p.push(format!("binding (set {}, binding {}): want set 0, bindings 0..=2", b.set, b.binding));
    }
    let find = |n: u32| i.bindings.iter().find(|b| b.set == 0 && b.binding == n);
    match (kind.input(), find(0)) {
        (Input::None, None) => {}
        (Input::None, Some(_)) => p.push(format!("{kind:?} makes its own points but has an input at binding 0")),
        (want, None) => p.push(format!("no input buffer at binding 0 (want {} bytes a point)", want.stride())),
        (want, Some(b)) => {
            if !b.readonly || b.length.is_some() || b.stride != want.stride() {
                p.push(format!(
                    "binding 0 must be a readonly runtime array of {} bytes an element (readonly {}, stride {}, length {:?})",
                    want.stride(), b.readonly, b.stride, b.length
                ));
            }
        }
    }
    match find(1) {
        None => p.push("no output buffer at binding 1".into()),
        Some(b) if b.length.is_some() || b.stride != 4 * kind.outputs() => p.push(format!(
            "binding 1 must be a runtime array of {} bytes an element (stride {}, length {:?})",
            4 * kind.outputs(),
            b.stride,
            b.length
        )),
        Some(_) => {}
    }
    match (tables.buffer(), find(2)) {
        (false, None) => {}
        (false, Some(_)) => p.push(format!("tables {tables:?} but a buffer at binding 2")),
        (true, None) => p.push(format!("tables {tables:?} but no table buffer at binding 2")),
        (true, Some(b)) => {
            // Runtime-sized too: HLSL's StructuredBuffer cannot say 256; the host binds 256 words.
            if !b.readonly || b.stride != 4 || b.length.is_some_and(|n| n != 256) {
                p.push("binding 2 must be the readonly table buffer of SPEC §11 (256 uint words)".into());
            }
        }
    }
    let members = i.push_constants.as_ref().map_or(&[][..], |b| &b.members[..]);
    for &(name, ty) in kind.push_members() {
        if !members.iter().any(|m| m.name == name && m.ty.to_string() == ty) {
            p.push(format!("no push constant `{name}: {ty}`"));
        }
    }
    if !members.first().is_some_and(|m| m.name == "count" && m.offset == 0) {
        p.push("the first push constant must be `count` at offset 0".into());
    }
    let spec: Vec<(u32, String, String)> =
        i.spec_constants.iter().map(|s| (u32::from(s.id), s.name.to_string(), s.ty.to_string())).collect();
    let mut want: Vec<(u32, String, String)> =
        kind.spec_constants().iter().map(|&(id, name, ty)| (id, name.into(), ty.into())).collect();
    if let Some(w) = workgroup {
        want.push((u32::from(w.size_id), "local_size_x".into(), "u32".into()));
        want.sort_by_key(|s| s.0);
    }
    if spec != want {
        p.push(format!("specialization constants {spec:?}, want {want:?}"));
    }
    match (workgroup, i.local_size_x_id) {
        (None, None) => {}
        (None, Some(id)) => p.push(format!("local_size_x is specialization constant {id}, but no `workgroup` says so")),
        (Some(w), id) if id != Some(w.size_id) => {
            p.push(format!("workgroup size_id {} but local_size_x's specialization id is {id:?}", w.size_id))
        }
        (Some(w), _) => {
            let default = i.spec_constants.iter().find(|s| s.id == w.size_id).and_then(|s| s.default);
            if default != Some(SpecValue::U32(i.local_size[0])) {
                p.push(format!("local_size_x's default {default:?} is not the local size {}", i.local_size[0]));
            }
            if w.preferred < i.local_size[0] {
                p.push(format!("workgroup preferred {} is below the default {}", w.preferred, i.local_size[0]));
            }
        }
    }
    if p.is_empty() { Ok(()) } else { Err(p.join("; ")) }
}

/// A manifest that cannot be read or does not describe its modules truthfully.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ManifestError {
    /// Not the manifest's JSON shape.
    #[error("not a manifest")]
    Json(#[source] serde_json::Error),
    /// An entry contradicts itself or its reflected interface.
    #[error("module `{module}`: {problem}")]
    Entry {
        /// The module.
        module: String,
        /// What is wrong.
        problem: String,
    },
}

impl Manifest {
    /// Parses a manifest and checks every entry ([`CatalogueEntry::consistent`], [`conforms`]).
    pub fn parse(json: &str) -> Result<Manifest, ManifestError> {
        let m: Manifest = serde_json::from_str(json).map_err(ManifestError::Json)?;
        for e in &m.modules {
            let c = &e.catalogue;
            c.consistent()
                .and_then(|()| conforms(c.kind, c.tables, c.workgroup, &e.interface))
                .map_err(|problem| ManifestError::Entry { module: c.name.clone(), problem })?;
        }
        Ok(m)
    }

    /// The module called `name`.
    pub fn module(&self, name: &str) -> Option<&ModuleEntry> {
        self.modules.iter().find(|m| m.name() == name)
    }
}
