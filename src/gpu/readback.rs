//! Texture readback: rows padded to wgpu's copy alignment on the GPU, read here in bands of
//! rows through one small staging buffer, each row decoded straight from the mapped
//! memory (no copy of the frame's bytes on the way).

use super::GpuError;

/// Bytes per row in a texture-to-buffer copy: `width · bytes_per_pixel` rounded up to
/// `COPY_BYTES_PER_ROW_ALIGNMENT` (256).
pub fn padded_bytes_per_row(width: u32, bytes_per_pixel: u32) -> u32 {
    let unpadded = width * bytes_per_pixel;
    unpadded.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

/// Reads a 16-byte-per-pixel texture (Rgba32Uint holding f32 bits) back as f32 RGBA.
pub(crate) fn read_rgba32(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    adapter: &str,
) -> Result<Vec<[f32; 4]>, GpuError> {
    read_pixels(device, queue, texture, adapter, |p: &[u8; 16]| {
        let channel = |k: usize| f32::from_bits(u32::from_le_bytes([p[k], p[k + 1], p[k + 2], p[k + 3]]));
        [channel(0), channel(4), channel(8), channel(12)]
    })
}

/// Reads a 4-byte-per-pixel texture (Rgba8Unorm) back as RGBA bytes.
pub(crate) fn read_rgba8(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    adapter: &str,
) -> Result<Vec<[u8; 4]>, GpuError> {
    read_pixels(device, queue, texture, adapter, |p: &[u8; 4]| *p)
}

/// Reads a 4-byte-per-pixel texture of one u32 channel (R32Uint) back.
pub(crate) fn read_r32(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    adapter: &str,
) -> Result<Vec<u32>, GpuError> {
    read_pixels(device, queue, texture, adapter, |p: &[u8; 4]| u32::from_le_bytes(*p))
}

/// Reads a texture of `N` bytes per pixel back, each pixel through `decode`, row-major.
fn read_pixels<T, const N: usize>(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    adapter: &str,
    decode: impl Fn(&[u8; N]) -> T,
) -> Result<Vec<T>, GpuError> {
    let mut pixels = Vec::with_capacity(texture.width() as usize * texture.height() as usize);
    read_texture(device, queue, texture, N as u32, adapter, |row| {
        pixels.extend(row.as_chunks::<N>().0.iter().map(&decode));
    })?;
    Ok(pixels)
}

/// The most bytes a readback band stages: small beside a large frame (on a CPU adapter
/// the staging buffer is host memory too), large enough that bands cost little.
const READBACK_BAND_BYTES: u64 = 16 << 20;

/// Copies a texture back in bands of rows, handing each row's bytes (without padding) to
/// `row`, top row first.
fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    bytes_per_pixel: u32,
    adapter: &str,
    mut row: impl FnMut(&[u8]),
) -> Result<(), GpuError> {
    let (width, height) = (texture.width(), texture.height());
    let padded = padded_bytes_per_row(width, bytes_per_pixel);
    let max_buffer = device.limits().max_buffer_size;
    let fits = max_buffer / u64::from(padded);
    let band_rows = (READBACK_BAND_BYTES / u64::from(padded)).max(1).min(fits).min(u64::from(height)) as u32;
    if band_rows == 0 {
        return Err(GpuError::TooLarge {
            what: format!("one {width}-pixel row of readback"),
            needed: u64::from(padded),
            limit: max_buffer,
            adapter: adapter.to_owned(),
        });
    }
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: u64::from(padded) * u64::from(band_rows),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut first_row = 0;
    while first_row < height {
        let rows = band_rows.min(height - first_row);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d { x: 0, y: first_row, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &staging,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(rows),
                },
            },
            wgpu::Extent3d { width, height: rows, depth_or_array_layers: 1 },
        );
        queue.submit([encoder.finish()]);
        let size = u64::from(padded) * u64::from(rows);
        let row_bytes = (width * bytes_per_pixel) as usize;
        with_mapped(device, &staging, size, "readback", |bytes| {
            for padded_row in bytes.chunks(padded as usize).take(rows as usize) {
                row(&padded_row[..row_bytes]);
            }
        })?;
        first_row += rows;
    }
    Ok(())
}

/// Maps the first `size` bytes of a MAP_READ buffer, waits for the GPU, copies them out
/// and unmaps the buffer again.
pub(crate) fn map_read(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    size: u64,
    what: &'static str,
) -> Result<Vec<u8>, GpuError> {
    with_mapped(device, buffer, size, what, <[u8]>::to_vec)
}

/// Maps the first `size` bytes of a MAP_READ buffer, waits for the GPU, hands the mapped
/// bytes to `read` and unmaps the buffer again.
fn with_mapped<R>(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    size: u64,
    what: &'static str,
    read: impl FnOnce(&[u8]) -> R,
) -> Result<R, GpuError> {
    let fail = |message: String| GpuError::Device { what, message };
    let slice = buffer.slice(..size);
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |result| {
        let _ = sender.send(result);
    });
    device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| fail(e.to_string()))?;
    receiver.recv().map_err(|e| fail(e.to_string()))?.map_err(|e| fail(e.to_string()))?;
    let out = read(&slice.get_mapped_range().map_err(|e| fail(e.to_string()))?);
    buffer.unmap();
    Ok(out)
}
