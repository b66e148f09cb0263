#![no_main]
//! Any bytes as a user's vertex shader, read as three.js GLSL and as WGSL: the translation
//! layer (rewrites, prelude, wrapper, loop bounding, validation) returns a module or an
//! error at a position inside the user's text, never panics.

use libfuzzer_sys::fuzz_target;
use shading_study::{shader::ShaderLanguage, shader::ShaderUse, shader::UserShader};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    for language in [ShaderLanguage::Glsl, ShaderLanguage::Wgsl] {
        let shader = UserShader { file: "fuzz".into(), language, text: text.into() };
        for purpose in [ShaderUse::Points, ShaderUse::Triangles] {
            if let Err(e) = shader.compile(purpose) {
                if let Some((line, column)) = e.at {
                    assert!(line >= 1 && line <= text.lines().count().max(1) + 1, "{e}");
                    assert!(column >= 1, "{e}");
                }
            }
        }
    }
});
