//! three.js `ShaderMaterial` GLSL as Vulkan GLSL 450 for naga's front end.
//!
//! three.js puts a prefix before a `ShaderMaterial`'s vertex shader that declares its
//! built-in uniforms and attributes; a student's shader uses them undeclared. Here a
//! prelude declares them instead: one uniform block with three.js's names and the
//! exercise's uniforms (`layout(set = 0, binding = 0)`, std140, mirrored by
//! [`ThreeUniforms`](crate::uniforms::ThreeUniforms)) and `position`, `normal` at
//! locations 0 and 1. The user's text follows, rewritten in place without moving a line
//! or a column: `#version`, precision statements and qualifiers blanked, declarations of
//! what the prelude provides blanked, a global `out` (GLSL ES 3.00's varying) blanked,
//! `varying` and `main` renamed by the preprocessor. An epilogue's `main` calls the user's
//! and writes what the crate reads.

use super::{Generated, ShaderError, ShaderUse, UserShader};

/// The uniforms a user's GLSL may read, with their GLSL types: three.js's built-ins, then
/// the exercise's. The prelude's block declares them in this order.
pub const PROVIDED_UNIFORMS: [(&str, &str); 13] = [
    ("modelMatrix", "mat4"),
    ("modelViewMatrix", "mat4"),
    ("projectionMatrix", "mat4"),
    ("viewMatrix", "mat4"),
    ("normalMatrix", "mat3"),
    ("cameraPosition", "vec3"),
    ("uMaterialColor", "vec3"),
    ("uKd", "float"),
    ("uLightAmbientColor", "vec3"),
    ("uKs", "float"),
    ("uLightDirection", "vec3"),
    ("uShininess", "float"),
    ("uLightColor", "vec3"),
];

/// The attributes a user's GLSL may read: the mesh's.
pub const PROVIDED_ATTRIBUTES: [(&str, &str); 2] = [("position", "vec3"), ("normal", "vec3")];

/// Precision words: GLSL ES needs them, GLSL 450 has no use for them.
const PRECISIONS: [&str; 3] = ["highp", "mediump", "lowp"];

fn prelude() -> String {
    let mut p = String::from(
        "#version 450\n\
         #define varying\n\
         #define main shading_study_user_main\n\
         layout(set = 0, binding = 0, std140) uniform ShadingStudyThree {\n",
    );
    for (name, ty) in PROVIDED_UNIFORMS {
        p.push_str(&format!("    {ty} {name};\n"));
    }
    p.push_str("};\n");
    for (k, (name, ty)) in PROVIDED_ATTRIBUTES.iter().enumerate() {
        p.push_str(&format!("layout(location = {k}) in {ty} {name};\n"));
    }
    p.push_str("uint shading_study_iterations = 0u;\n");
    p
}

const POINTS_EPILOGUE: &str = "
#undef main
layout(set = 0, binding = 1, std140) uniform ShadingStudyGrid { uint shading_study_rows; };
layout(location = 0) flat out vec3 shading_study_color;
layout(location = 1) flat out vec4 shading_study_clip;
layout(location = 2) flat out uint shading_study_loops;
void main() {
    shading_study_user_main();
    shading_study_color = vColor;
    shading_study_clip = gl_Position;
    shading_study_loops = shading_study_iterations;
    uint i = uint(gl_VertexIndex);
    gl_Position = vec4((float(i % 1024u) + 0.5) / 512.0 - 1.0,
                       1.0 - (float(i / 1024u) + 0.5) * 2.0 / float(shading_study_rows), 0.5, 1.0);
}
";

const TRIANGLES_EPILOGUE: &str = "
#undef main
layout(location = 2) in vec4 shading_study_vertex_terms;
layout(location = 0) out vec3 shading_study_color;
layout(location = 1) out vec4 shading_study_terms;
void main() {
    shading_study_user_main();
    shading_study_color = vColor;
    shading_study_terms = shading_study_vertex_terms;
}
";

/// A token of the user's text: an identifier or number, or one punctuation character.
#[derive(Debug, Clone, Copy)]
struct Token<'a> {
    text: &'a str,
    start: usize,
    /// Brace and parenthesis depth before it: 0 is the global scope (not a function's
    /// body, nor its parameters).
    depth: u32,
}

/// The user's tokens outside comments and preprocessor lines (which are returned apart,
/// as byte ranges of whole lines).
fn tokens(text: &str) -> (Vec<Token<'_>>, Vec<std::ops::Range<usize>>) {
    let bytes = text.as_bytes();
    let (mut out, mut directives) = (Vec::new(), Vec::new());
    let (mut i, mut depth, mut line_start) = (0, 0u32, true);
    while i < bytes.len() {
        let c = bytes[i];
        if c == b'\n' {
            line_start = true;
            i += 1;
            continue;
        }
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if line_start && c == b'#' {
            let end = text[i..].find('\n').map_or(text.len(), |e| i + e);
            directives.push(i..end);
            i = end;
            continue;
        }
        line_start = false;
        if text[i..].starts_with("//") {
            i = text[i..].find('\n').map_or(text.len(), |e| i + e);
            continue;
        }
        if text[i..].starts_with("/*") {
            i = text[i + 2..].find("*/").map_or(text.len(), |e| i + 2 + e + 2);
            continue;
        }
        let start = i;
        if c.is_ascii_alphanumeric() || c == b'_' {
            while i < bytes.len()
                && (bytes[i].is_ascii_alphanumeric()
                    || bytes[i] == b'_'
                    || bytes[i] == b'.' && bytes[start].is_ascii_digit())
            {
                i += 1;
            }
        } else {
            i += text[i..].chars().next().map_or(1, char::len_utf8);
        }
        let token = Token { text: &text[start..i], start, depth };
        match c {
            b'{' | b'(' => depth += 1,
            b'}' | b')' => depth = depth.saturating_sub(1),
            _ => {}
        }
        out.push(token);
    }
    (out, directives)
}

/// The user's text with the rewrites that keep lines and columns: each blanked byte
/// becomes a space (newlines stay).
struct Rewrite {
    bytes: Vec<u8>,
}

impl Rewrite {
    fn blank(&mut self, range: std::ops::Range<usize>) {
        for b in &mut self.bytes[range] {
            if *b != b'\n' && *b != b'\r' {
                *b = b' ';
            }
        }
    }
}

/// The user's (line, column), 1-based, of a byte offset into their text.
fn position(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (before.matches('\n').count() + 1, before[line_start..].chars().count() + 1)
}

/// The generated Vulkan GLSL for `purpose`, or the first thing in the user's text that the
/// crate cannot give it (an unknown uniform or attribute, a fragment output).
pub(super) fn generate(shader: &UserShader, purpose: ShaderUse) -> Result<Generated, ShaderError> {
    let text = &shader.text;
    let error = |offset: usize, message: String| ShaderError {
        file: shader.file.clone(),
        at: Some(position(text, offset)),
        message,
    };
    let mut rewrite = Rewrite { bytes: text.as_bytes().to_vec() };
    let (tokens, directives) = tokens(text);
    for range in directives {
        let directive = text[range.clone()].trim_start_matches('#').trim_start();
        if directive.starts_with("version") || directive.starts_with("extension") {
            rewrite.blank(range);
        }
    }
    // The first token of the current global statement (a `layout(…)` before a qualifier
    // belongs to the declaration it qualifies).
    let mut statement_start = 0;
    let mut k = 0;
    while k < tokens.len() {
        let t = tokens[k];
        if PRECISIONS.contains(&t.text) {
            rewrite.blank(t.start..t.start + t.text.len());
        }
        if t.text == "gl_FragColor" || t.text == "gl_FragCoord" {
            return Err(error(
                t.start,
                format!("`{}` belongs to a fragment shader; a vertex shader writes `vColor` and `gl_Position`", t.text),
            ));
        }
        let statement_end = || tokens[k..].iter().position(|t| t.text == ";").map(|e| k + e);
        let from = tokens[statement_start].start;
        if t.depth == 0 && t.text == "precision" {
            let end = statement_end().unwrap_or(tokens.len() - 1);
            rewrite.blank(from..tokens[end].start + 1);
            k = end + 1;
            statement_start = k.min(tokens.len() - 1);
            continue;
        }
        if t.depth == 0 && matches!(t.text, "uniform" | "attribute" | "in") {
            let Some(end) = statement_end() else { break };
            check_declaration(&tokens[k..end], t.text, &error)?;
            rewrite.blank(from..tokens[end].start + 1);
            k = end + 1;
            statement_start = k.min(tokens.len() - 1);
            continue;
        }
        if t.depth == 0 && matches!(t.text, "out" | "flat" | "smooth" | "noperspective" | "centroid" | "invariant") {
            // A global `out` is GLSL ES 3.00's varying: a plain global here.
            rewrite.blank(from..t.start + t.text.len());
        }
        if (t.text == ";" && t.depth == 0) || (t.text == "}" && t.depth == 1) {
            statement_start = (k + 1).min(tokens.len() - 1);
        }
        k += 1;
    }
    let user = String::from_utf8(rewrite.bytes).expect("only ASCII bytes were replaced");
    let prelude = prelude();
    let epilogue = match purpose {
        ShaderUse::Points => POINTS_EPILOGUE,
        ShaderUse::Triangles => TRIANGLES_EPILOGUE,
    };
    let start = prelude.len();
    let generated = format!("{prelude}{user}\n{epilogue}");
    Ok(Generated {
        user: start..start + user.len(),
        text: generated,
        outside: "the crate's wrapper reads `vColor` (declare `varying vec3 vColor;` and write it in `main`) \
                  and calls `void main()`",
    })
}

/// A global `uniform`, `attribute` or `in` declaration (its tokens up to the `;`) checked
/// against what the prelude provides.
fn check_declaration(
    statement: &[Token],
    keyword: &str,
    error: &dyn Fn(usize, String) -> ShaderError,
) -> Result<(), ShaderError> {
    let provided: &[(&str, &str)] = if keyword == "uniform" { &PROVIDED_UNIFORMS } else { &PROVIDED_ATTRIBUTES };
    let list = || provided.iter().map(|(n, t)| format!("{t} {n}")).collect::<Vec<_>>().join(", ");
    let words: Vec<&Token> =
        statement[1..].iter().filter(|t| !PRECISIONS.contains(&t.text) && t.text != "const").collect();
    let Some(ty) = words.first() else {
        return Err(error(statement[0].start, format!("an empty `{keyword}` declaration")));
    };
    if words.iter().any(|t| t.text == "{" || t.text == "[") {
        return Err(error(
            ty.start,
            format!("a `{keyword}` block or array is not provided; the crate provides {}", list()),
        ));
    }
    for name in words[1..].iter().filter(|t| t.text != ",") {
        if !name.text.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
            return Err(error(
                name.start,
                format!("`{}` where a name belongs: write `{keyword} TYPE NAME;`", name.text),
            ));
        }
        match provided.iter().find(|(n, _)| *n == name.text) {
            Some((_, expected)) if *expected == ty.text => {}
            Some((_, expected)) => {
                return Err(error(
                    ty.start,
                    format!("`{}` is a {expected} here (declare it `{keyword} {expected} {}`)", name.text, name.text),
                ))
            }
            None => {
                let what = if keyword == "uniform" { "uniform" } else { "attribute" };
                return Err(error(
                    name.start,
                    format!("reads {what} `{}`, which the crate does not provide; it provides {}", name.text, list()),
                ));
            }
        }
    }
    Ok(())
}

/// naga's GLSL front end on the generated text: the module, or the first error's span.
pub(super) fn parse(generated: &Generated) -> Result<naga::Module, (Vec<std::ops::Range<usize>>, String)> {
    let mut frontend = naga::front::glsl::Frontend::default();
    let options = naga::front::glsl::Options::from(naga::ShaderStage::Vertex);
    frontend.parse(&options, &generated.text).map_err(|errors| {
        let first = errors.errors.first();
        let spans = errors.errors.iter().filter_map(|e| e.meta.to_range()).collect();
        let mut message = first.map_or_else(|| "naga could not parse it".to_owned(), |e| e.kind.to_string());
        if message.starts_with("Unknown variable") {
            let names: Vec<&str> = PROVIDED_UNIFORMS.iter().chain(&PROVIDED_ATTRIBUTES).map(|(n, _)| *n).collect();
            message.push_str(&format!(" (declare it, or use what the crate provides: {})", names.join(", ")));
        }
        (spans, message)
    })
}
