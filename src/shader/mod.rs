//! A user's vertex shader at the edge: three.js-style GLSL (as a student writes it for a
//! `ShaderMaterial`) or WGSL of a documented signature, turned into a validated naga
//! module with the crate's interface around it, every error mapped back to the user's
//! file, line and column. Below this edge a user's shader is one more pipeline over the
//! same mesh and targets; nothing here touches the GPU.

mod bound;
mod glsl;
mod wgsl;

use std::fmt;
use std::path::Path;

pub use bound::LOOP_ITERATION_LIMIT;
pub use glsl::{PROVIDED_ATTRIBUTES, PROVIDED_UNIFORMS};

/// The largest shader file read: far beyond any vertex shader, so a huge file is refused
/// before it is parsed.
pub const MAX_SHADER_BYTES: usize = 256 * 1024;

/// The language of a user's shader.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShaderLanguage {
    /// three.js `ShaderMaterial` GLSL: GLSL ES 1.00 (`attribute`, `varying`) or 3.00
    /// (`in`, `out`) without `#version`, the built-ins undeclared.
    Glsl,
    /// WGSL: a function `vertex(input: VertexInput) -> VertexOutput` over the crate's
    /// `scene` uniforms.
    Wgsl,
}

/// A user's vertex shader: its text and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct UserShader {
    /// The file as the user named it (for messages).
    pub file: String,
    /// Its language.
    pub language: ShaderLanguage,
    /// Its text.
    pub text: String,
}

/// What the wrapped shader is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ShaderUse {
    /// Each vertex drawn as one point at its own pixel, its colour, clip position and loop
    /// count written flat: the per-vertex values, read back exactly.
    Points,
    /// The mesh's triangles as the user's shader places them, its colour interpolated (and
    /// the lighting factors passed through from a vertex attribute): a render to diff.
    Triangles,
}

impl ShaderUse {
    /// The vertex entry point of the wrapped module.
    pub fn entry_point(self, language: ShaderLanguage) -> &'static str {
        match (language, self) {
            (ShaderLanguage::Glsl, _) => "main",
            (ShaderLanguage::Wgsl, ShaderUse::Points) => "shading_study_points",
            (ShaderLanguage::Wgsl, ShaderUse::Triangles) => "shading_study_triangles",
        }
    }
}

/// Why a user's shader cannot be used: where in the user's file, and what.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct ShaderError {
    /// The user's file.
    pub file: String,
    /// 1-based line and column in the user's file, where the error has one.
    pub at: Option<(usize, usize)>,
    /// What is wrong, and what would fix it.
    pub message: String,
}

impl fmt::Display for ShaderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.at {
            Some((line, column)) => write!(f, "{}:{line}:{column}: {}", self.file, self.message),
            None => write!(f, "{}: {}", self.file, self.message),
        }
    }
}

impl UserShader {
    /// Reads a shader file: `.wgsl` is WGSL, anything else three.js GLSL.
    pub fn read(path: &Path) -> Result<UserShader, ShaderError> {
        let file = path.display().to_string();
        let refuse = |message: String| ShaderError { file: file.clone(), at: None, message };
        let bytes = std::fs::read(path).map_err(|e| refuse(format!("cannot read it: {e}")))?;
        if bytes.len() > MAX_SHADER_BYTES {
            return Err(refuse(format!(
                "{} bytes; a vertex shader is read up to {MAX_SHADER_BYTES} bytes",
                bytes.len()
            )));
        }
        let text = String::from_utf8(bytes).map_err(|e| refuse(format!("not UTF-8 text ({e})")))?;
        let language = match path.extension().and_then(|e| e.to_str()) {
            Some("wgsl") => ShaderLanguage::Wgsl,
            _ => ShaderLanguage::Glsl,
        };
        Ok(UserShader { file, language, text })
    }

    /// The shader wrapped for `purpose`, parsed, loop-bounded and validated: the module a
    /// pipeline is built from.
    pub fn compile(&self, purpose: ShaderUse) -> Result<naga::Module, ShaderError> {
        let generated = match self.language {
            ShaderLanguage::Glsl => glsl::generate(self, purpose)?,
            ShaderLanguage::Wgsl => wgsl::generate(self, purpose),
        };
        let mut module = match self.language {
            ShaderLanguage::Glsl => glsl::parse(&generated).map_err(|(span, m)| generated.error(self, span, m))?,
            ShaderLanguage::Wgsl => wgsl::parse(&generated).map_err(|(span, m)| generated.error(self, span, m))?,
        };
        bound::bound_loops(&mut module).map_err(|m| ShaderError { file: self.file.clone(), at: None, message: m })?;
        validate(&module).map_err(|(span, m)| generated.error(self, span, m))?;
        Ok(module)
    }

    /// The first line of code (not a comment or a declaration) holding any of `words`.
    pub fn line_with(&self, words: &[&str]) -> Option<usize> {
        self.text
            .lines()
            .enumerate()
            .filter(|(_, l)| {
                let code = l.split("//").next().unwrap_or("").trim_start();
                !code.starts_with("uniform") && words.iter().any(|w| code.contains(w))
            })
            .map(|(k, _)| k + 1)
            .next()
    }

    /// The shader compiled for both uses: what its pipelines are built from.
    pub fn compile_both(&self) -> Result<Compiled, ShaderError> {
        Ok(Compiled {
            file: self.file.clone(),
            language: self.language,
            points: self.compile(ShaderUse::Points)?,
            triangles: self.compile(ShaderUse::Triangles)?,
        })
    }

    /// The line of the user's file that most likely holds a mistake in the colour: the
    /// last one that writes `vColor` (GLSL) or builds the returned `VertexOutput` (WGSL).
    pub fn color_line(&self) -> Option<usize> {
        let needle = match self.language {
            ShaderLanguage::Glsl => "vColor",
            ShaderLanguage::Wgsl => "VertexOutput(",
        };
        self.text
            .lines()
            .enumerate()
            .filter(|(_, l)| {
                let code = l.split("//").next().unwrap_or("");
                code.contains(needle) && (self.language == ShaderLanguage::Wgsl || is_assignment_to(code, needle))
            })
            .map(|(k, _)| k + 1)
            .last()
    }
}

/// A user's shader compiled and validated for both uses, once.
#[derive(Debug, Clone)]
pub struct Compiled {
    /// The user's file (for messages).
    pub file: String,
    /// Its language.
    pub language: ShaderLanguage,
    /// The module for [`ShaderUse::Points`].
    pub points: naga::Module,
    /// The module for [`ShaderUse::Triangles`].
    pub triangles: naga::Module,
}

/// Whether `code` assigns to `name` (`name =`, `name +=`, not `==`).
fn is_assignment_to(code: &str, name: &str) -> bool {
    code.match_indices(name).any(|(i, _)| {
        let rest = code[i + name.len()..].trim_start();
        let rest = rest.strip_prefix(['+', '-', '*', '/']).unwrap_or(rest);
        rest.starts_with('=') && !rest.starts_with("==")
    })
}

/// The generated source: a prelude, the user's text (rewritten in place, the same lines
/// and columns), an epilogue.
pub(crate) struct Generated {
    /// The whole source given to naga.
    pub text: String,
    /// Where the user's text starts in it (bytes) and its length.
    pub user: std::ops::Range<usize>,
    /// What an error outside the user's text means, for the user.
    pub outside: &'static str,
}

impl Generated {
    /// The user's (line, column), 1-based, of a byte offset into the generated text; none
    /// outside the user's part.
    fn user_position(&self, offset: usize) -> Option<(usize, usize)> {
        if !self.user.contains(&offset) && offset != self.user.end {
            return None;
        }
        let before = &self.text[self.user.start..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Some((line, before[line_start..].chars().count() + 1))
    }

    /// An error at `spans` (byte ranges of the generated text) in the user's terms: at the
    /// first that lies in the user's text.
    fn error(&self, shader: &UserShader, spans: Vec<std::ops::Range<usize>>, message: String) -> ShaderError {
        let at = spans.iter().find_map(|s| self.user_position(s.start));
        let message = match at {
            Some(_) => message,
            None => format!("{message} ({})", self.outside),
        };
        ShaderError { file: shader.file.clone(), at, message }
    }
}

/// naga's validation of the whole module: what a GPU driver would otherwise meet first.
fn validate(module: &naga::Module) -> Result<naga::valid::ModuleInfo, (Vec<std::ops::Range<usize>>, String)> {
    let mut validator =
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty());
    validator.validate(module).map_err(|e| {
        let spans = e.spans().filter_map(|(s, _)| s.to_range()).collect();
        let mut message = e.as_inner().to_string();
        let mut source = std::error::Error::source(e.as_inner());
        while let Some(s) = source {
            message.push_str(": ");
            message.push_str(&s.to_string());
            source = s.source();
        }
        (spans, message)
    })
}
