//! The filesystem edge: reading text and PNGs, writing files atomically, the built-in
//! suites and scenes.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::frame::{Frame, Pixels8};

/// The suites built into the binary, by name, so the main job runs wherever the user
/// stands; their scenes are built in too.
const BUILTIN_SUITES: [(&str, &str); 2] = [
    ("default", include_str!("../assets/suites/default.json")),
    ("quick", include_str!("../assets/suites/quick.json")),
];
const BUILTIN_SCENES: [(&str, &str); 10] = [
    ("exercise.json", include_str!("../assets/scenes/exercise.json")),
    ("sphere.json", include_str!("../assets/scenes/sphere.json")),
    ("sphere-small.json", include_str!("../assets/scenes/sphere-small.json")),
    ("plane.json", include_str!("../assets/scenes/plane.json")),
    ("plane-small.json", include_str!("../assets/scenes/plane-small.json")),
    ("point-light.json", include_str!("../assets/scenes/point-light.json")),
    ("spot-light.json", include_str!("../assets/scenes/spot-light.json")),
    ("exercise-point-lights.json", include_str!("../assets/scenes/exercise-point-lights.json")),
    ("spot-sphere.json", include_str!("../assets/scenes/spot-sphere.json")),
    ("still-life.json", include_str!("../assets/scenes/still-life.json")),
];

/// Where a built-in suite sits among the built-in assets: its scene paths
/// (`../scenes/…`) resolve against it, to [`builtin_scene`].
pub fn builtin_suite(name: &str) -> Option<(PathBuf, &'static str)> {
    BUILTIN_SUITES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(n, text)| (Path::new("assets/suites").join(format!("{n}.json")), *text))
}

/// The names of the built-in suites.
pub fn builtin_suite_names() -> Vec<&'static str> {
    BUILTIN_SUITES.iter().map(|(n, _)| *n).collect()
}

/// A built-in scene by its path as a built-in suite names it (`assets/suites/../scenes/X`,
/// or `assets/scenes/X`).
pub fn builtin_scene(path: &Path) -> Option<&'static str> {
    let mut parts: Vec<&std::ffi::OsStr> = Vec::new();
    for component in path.components() {
        match component {
            std::path::Component::ParentDir => {
                parts.pop();
            }
            std::path::Component::Normal(part) => parts.push(part),
            _ => {}
        }
    }
    match parts.as_slice() {
        [assets, scenes, file] if *assets == "assets" && *scenes == "scenes" => {
            BUILTIN_SCENES.iter().find(|(n, _)| std::ffi::OsStr::new(n) == *file).map(|(_, text)| *text)
        }
        _ => None,
    }
}

/// A file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// Reading failed.
    #[error("{}: cannot read: {cause}{hint}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The OS error (part of the message, not a separate cause, to keep it one line).
        cause: std::io::Error,
        /// What to do about it.
        hint: &'static str,
    },
    /// Writing failed.
    #[error("{}: cannot write: {cause}; choose an output folder you can write to", path.display())]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        cause: std::io::Error,
    },
    /// A file is not a readable PNG image.
    #[error("{}: not a PNG image ({message}); give a PNG file", path.display())]
    Decode {
        /// The file.
        path: PathBuf,
        /// The decoder's message.
        message: String,
    },
    /// PNG encoding failed.
    #[error("{}: cannot encode PNG: {message}", path.display())]
    Encode {
        /// The file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
}

/// Reads a whole text file, with a hint when the path is a folder or missing.
pub fn read_text(path: &Path) -> Result<String, IoError> {
    fs::read_to_string(path).map_err(|cause| {
        let hint = if path.is_dir() {
            "; it is a folder, give a file"
        } else if !path.exists() {
            "; check the path"
        } else {
            ""
        };
        IoError::Read { path: path.to_owned(), cause, hint }
    })
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so
/// the path holds either its old content or the new one, never a partial file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let write_err = |cause| IoError::Write { path: path.to_owned(), cause };
    let folder = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let mut temp = tempfile::NamedTempFile::new_in(folder).map_err(write_err)?;
    temp.write_all(bytes).map_err(write_err)?;
    // Temporary files are created owner-only; a report is meant to be read by others.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        temp.as_file().set_permissions(fs::Permissions::from_mode(0o644)).map_err(write_err)?;
    }
    temp.as_file().sync_all().map_err(write_err)?;
    temp.persist(path).map_err(|e| write_err(e.error))?;
    Ok(())
}

/// Copies a file atomically (see [`write_atomic`]).
pub fn copy_atomic(from: &Path, to: &Path) -> Result<(), IoError> {
    let bytes = fs::read(from).map_err(|cause| IoError::Read { path: from.to_owned(), cause, hint: "" })?;
    write_atomic(to, &bytes)
}

/// Removes the file at `path` where there is one.
pub fn remove_if_present(path: &Path) -> Result<(), IoError> {
    match fs::remove_file(path) {
        Err(cause) if cause.kind() != std::io::ErrorKind::NotFound => {
            Err(IoError::Write { path: path.to_owned(), cause })
        }
        _ => Ok(()),
    }
}

/// Checks that the folder `from` holds only plain files and folders, so that copying it
/// reads nothing outside it; the error names the first link or other file found.
pub fn check_plain_tree(from: &Path) -> Result<(), IoError> {
    let read_err = |path: &Path, cause| IoError::Read { path: path.to_owned(), cause, hint: "" };
    let meta = fs::symlink_metadata(from).map_err(|e| read_err(from, e))?;
    if meta.is_file() {
        return Ok(());
    }
    if !meta.is_dir() {
        return Err(read_err(from, std::io::Error::other("a link or special file, where plain files are expected")));
    }
    for entry in fs::read_dir(from).map_err(|e| read_err(from, e))? {
        check_plain_tree(&entry.map_err(|e| read_err(from, e))?.path())?;
    }
    Ok(())
}

/// Copies the folder `from` into `to` (made where missing), file by file, each atomically.
/// Only plain files and folders are copied: a link is an error, so a folder from elsewhere
/// cannot make the copy read or write outside it.
pub fn copy_tree(from: &Path, to: &Path) -> Result<(), IoError> {
    let read_err = |path: &Path, cause| IoError::Read { path: path.to_owned(), cause, hint: "" };
    let root = fs::symlink_metadata(from).map_err(|e| read_err(from, e))?;
    if !root.is_dir() {
        return Err(read_err(from, std::io::Error::other("not a plain folder (a link?); copy only plain folders")));
    }
    create_dir(to)?;
    let mut entries: Vec<fs::DirEntry> =
        fs::read_dir(from).map_err(|e| read_err(from, e))?.collect::<Result<_, _>>().map_err(|e| read_err(from, e))?;
    entries.sort_by_key(|e| e.file_name());
    for entry in entries {
        let path = entry.path();
        let kind = entry.file_type().map_err(|e| read_err(&path, e))?;
        let target = to.join(entry.file_name());
        if kind.is_dir() {
            copy_tree(&path, &target)?;
        } else if kind.is_file() {
            copy_atomic(&path, &target)?;
        } else {
            let cause = std::io::Error::other("not a plain file or folder (a link?); copy only plain files");
            return Err(read_err(&path, cause));
        }
    }
    Ok(())
}

/// Memory the system can still give this process, in bytes (Linux's MemAvailable); `None`
/// where it cannot be read.
pub fn available_memory() -> Option<u64> {
    let info = fs::read_to_string("/proc/meminfo").ok()?;
    let kib: u64 = info
        .lines()
        .find_map(|l| l.strip_prefix("MemAvailable:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kib * 1024)
}

/// Creates a folder and its parents.
pub fn create_dir(path: &Path) -> Result<(), IoError> {
    fs::create_dir_all(path).map_err(|cause| IoError::Write { path: path.to_owned(), cause })
}

/// Writes an 8-bit RGB image as a PNG, atomically. Fast compression (fdeflate) and the Up
/// filter: of the png crate's filters it is the fastest both to encode and to decode (a
/// render written here is often the next diff's input), for files about a fifth larger
/// than the adaptive filter's.
pub fn write_png(path: &Path, image: &image::RgbImage) -> Result<(), IoError> {
    let bytes = encode_png(image).map_err(|message| IoError::Encode { path: path.to_owned(), message })?;
    write_atomic(path, &bytes)
}

/// An 8-bit RGB image's PNG bytes, as [`write_png`] writes them.
pub fn encode_png(image: &image::RgbImage) -> Result<Vec<u8>, String> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let mut bytes = Vec::new();
    let encoder = PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Up);
    image.write_with_encoder(encoder).map_err(|e| e.to_string())?;
    Ok(bytes)
}

/// Writes a frame's displayed colour (clamped, 8-bit, no sRGB encoding) as a PNG.
pub fn write_frame_png(path: &Path, frame: &Frame) -> Result<(), IoError> {
    let image = image::RgbImage::from_raw(frame.width, frame.height, frame.to_rgb8())
        .expect("a frame's buffer matches its size");
    write_png(path, &image)
}

/// Reads a PNG (any bit depth, with or without alpha) as a [`Frame`]: 8-bit colours,
/// coverage where alpha > 0 (every pixel of an opaque image), no terms.
pub fn load_png_frame(path: &Path) -> Result<Frame, IoError> {
    Ok(load_png(path)?.to_frame())
}

/// Reads a PNG as 8-bit pixels: RGB when it has no alpha, else RGBA (other bit depths and
/// grey converted).
pub fn load_png(path: &Path) -> Result<Pixels8, IoError> {
    let bytes = fs::read(path).map_err(|cause| IoError::Read {
        path: path.to_owned(),
        cause,
        hint: if path.is_dir() { "; it is a folder, give a PNG file" } else { "; check the path" },
    })?;
    let image = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .map_err(|e| IoError::Decode { path: path.to_owned(), message: e.to_string() })?;
    let (width, height) = (image.width(), image.height());
    let (channels, data) = match image {
        image::DynamicImage::ImageRgb8(rgb) => (3, rgb.into_raw()),
        image::DynamicImage::ImageRgba8(rgba) => (4, rgba.into_raw()),
        other if other.color().has_alpha() => (4, other.to_rgba8().into_raw()),
        other => (3, other.to_rgb8().into_raw()),
    };
    Ok(Pixels8 { width, height, channels, data })
}
