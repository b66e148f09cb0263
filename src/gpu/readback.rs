//! Texture readback: rows padded to wgpu's copy alignment on the GPU, unpadded here, in
//! bands of rows when a whole image would exceed the largest buffer the device allows.

use super::GpuError;

/// Bytes per row in a texture-to-buffer copy: `width · bytes_per_pixel` rounded up to
/// `COPY_BYTES_PER_ROW_ALIGNMENT` (256).
pub fn padded_bytes_per_row(width: u32, bytes_per_pixel: u32) -> u32 {
    let unpadded = width * bytes_per_pixel;
    unpadded.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

/// Drops each row's padding: `rows` rows of `padded` bytes become rows of `row_bytes`.
pub fn unpad_rows(padded_data: &[u8], row_bytes: usize, padded: usize, rows: usize) -> Vec<u8> {
    let mut out = Vec::with_capacity(row_bytes * rows);
    for row in padded_data.chunks(padded).take(rows) {
        out.extend_from_slice(&row[..row_bytes]);
    }
    out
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
    read_texture(device, queue, texture, N as u32, adapter, |bytes| {
        pixels.extend(bytes.as_chunks::<N>().0.iter().map(&decode));
    })?;
    Ok(pixels)
}

/// Copies a texture back in bands of rows (as many as the largest buffer holds), handing
/// each band's unpadded bytes to `band`, top band first.
fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
    bytes_per_pixel: u32,
    adapter: &str,
    mut band: impl FnMut(&[u8]),
) -> Result<(), GpuError> {
    let (width, height) = (texture.width(), texture.height());
    let padded = padded_bytes_per_row(width, bytes_per_pixel);
    let max_buffer = device.limits().max_buffer_size;
    let band_rows = (max_buffer / u64::from(padded)).min(u64::from(height)) as u32;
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
        let mapped = map_read(device, &staging, size, "readback")?;
        band(&unpad_rows(&mapped, (width * bytes_per_pixel) as usize, padded as usize, rows as usize));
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
    let fail = |message: String| GpuError::Device { what, message };
    let slice = buffer.slice(..size);
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |result| {
        let _ = sender.send(result);
    });
    device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| fail(e.to_string()))?;
    receiver.recv().map_err(|e| fail(e.to_string()))?.map_err(|e| fail(e.to_string()))?;
    let bytes = slice.get_mapped_range().map_err(|e| fail(e.to_string()))?.to_vec();
    buffer.unmap();
    Ok(bytes)
}
