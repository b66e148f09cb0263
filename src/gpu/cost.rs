//! What a pass costs: GPU time from timestamp queries and shader invocations from
//! pipeline-statistics queries, where the adapter has them.

use serde::{Deserialize, Serialize};

use super::GpuError;
use crate::shading::ShadingModel;

/// Repeated measurements summarized: median and minimum, each with the interval its noise
/// allows, and the maximum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// Median.
    pub median: f64,
    /// Lower end of the median's distribution-free confidence interval (at least 95 %;
    /// the minimum below 6 repetitions).
    pub median_low: f64,
    /// Upper end of that interval.
    pub median_high: f64,
    /// Fastest.
    pub min: f64,
    /// Upper end of the minimum's 97.5 % bootstrap interval (its lower end is the minimum).
    pub min_high: f64,
    /// Slowest.
    pub max: f64,
    /// Number of measurements.
    pub repetitions: u32,
}

/// Two-sided miss rate of the intervals: 95 % confidence.
const MISS: f64 = 0.05;

impl Timing {
    /// Summary of `samples` (not empty).
    pub fn of(samples: &[f64]) -> Timing {
        let mut sorted = samples.to_vec();
        sorted.sort_by(f64::total_cmp);
        let n = sorted.len();
        let median = if n % 2 == 1 { sorted[n / 2] } else { 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]) };
        let k = median_interval_rank(n);
        Timing {
            median,
            median_low: sorted[k - 1],
            median_high: sorted[n - k],
            min: sorted[0],
            min_high: sorted[minimum_interval_rank(n) - 1],
            max: sorted[n - 1],
            repetitions: n as u32,
        }
    }
}

/// The rank k (1-based) whose order statistics x₍k₎ and x₍n+1−k₎ bound the median with at
/// least 95 % confidence: the largest k with P(Binomial(n, ½) < k) ≤ 2.5 %, and 1 when
/// none is (n < 6).
pub fn median_interval_rank(n: usize) -> usize {
    let mut below = 0.0; // P(Binomial(n, ½) ≤ j)
    let mut ln_choose = 0.0; // ln C(n, j), in logs so that large n does not underflow
    let mut k = 1;
    for j in 0..n / 2 {
        below += (ln_choose - n as f64 * std::f64::consts::LN_2).exp();
        if below > MISS / 2.0 {
            break;
        }
        k = j + 1;
        ln_choose += ((n - j) as f64 / (j + 1) as f64).ln();
    }
    k
}

/// The rank m (1-based) of the 97.5 % upper end of the minimum's bootstrap distribution:
/// a resample of n misses the m smallest with probability ((n − m)/n)ⁿ, so m is the
/// smallest rank where that falls to 2.5 %.
pub fn minimum_interval_rank(n: usize) -> usize {
    (1..=n).find(|&m| ((n - m) as f64 / n as f64).powi(n as i32) <= MISS / 2.0).unwrap_or(n)
}

crate::names::spelled! {
    /// Which statistic of a pass's repetitions the study ranks costs by.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Statistic {
        /// The median, with its order-statistic confidence interval.
        Median = "median",
        /// The minimum, with its bootstrap interval.
        Minimum = "minimum",
    }
}

impl Statistic {
    /// Its value in `t`.
    pub fn value(self, t: &Timing) -> f64 {
        match self {
            Statistic::Median => t.median,
            Statistic::Minimum => t.min,
        }
    }

    /// The interval its noise allows in `t`.
    pub fn interval(self, t: &Timing) -> (f64, f64) {
        match self {
            Statistic::Median => (t.median_low, t.median_high),
            Statistic::Minimum => (t.min, t.min_high),
        }
    }
}

/// Shader invocations of one pass, as the adapter counts them.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipelineStatistics {
    /// Vertex shader invocations (Gouraud's lighting evaluations).
    pub vertex_shader_invocations: u64,
    /// Primitives the clipper passed on to rasterization.
    pub clipper_primitives_out: u64,
    /// Fragment shader invocations (Phong's lighting evaluations).
    pub fragment_shader_invocations: u64,
}

/// The measured cost of one model's pass over a prepared scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PassCost {
    /// The model measured.
    pub model: ShadingModel,
    /// Vertices in the mesh.
    pub vertices: u32,
    /// Triangles in the mesh.
    pub triangles: u32,
    /// GPU time of the pass in milliseconds; null where unavailable.
    pub gpu_time_ms: Option<Timing>,
    /// Why `gpu_time_ms` is null.
    pub gpu_time_unavailable: Option<String>,
    /// Shader invocations; null where unavailable.
    pub pipeline_statistics: Option<PipelineStatistics>,
    /// Why `pipeline_statistics` is null.
    pub pipeline_statistics_unavailable: Option<String>,
}

const NO_TIMESTAMPS: &str = "the adapter has no timestamp queries (wgpu feature TIMESTAMP_QUERY)";
const NO_STATISTICS: &str =
    "the adapter has no pipeline-statistics queries (wgpu feature PIPELINE_STATISTICS_QUERY), as on GL";

impl PassCost {
    pub(crate) fn new(
        model: ShadingModel,
        vertices: u32,
        triangles: u32,
        gpu_time: Option<Timing>,
        statistics: Option<PipelineStatistics>,
    ) -> PassCost {
        PassCost {
            model,
            vertices,
            triangles,
            gpu_time_unavailable: gpu_time.is_none().then(|| NO_TIMESTAMPS.to_owned()),
            gpu_time_ms: gpu_time,
            pipeline_statistics_unavailable: statistics.is_none().then(|| NO_STATISTICS.to_owned()),
            pipeline_statistics: statistics,
        }
    }

    /// Lighting evaluations counted by the GPU: vertex shader invocations for Gouraud,
    /// fragment shader invocations for Phong. Null without pipeline statistics.
    pub fn lighting_evaluations(&self) -> Option<u64> {
        self.pipeline_statistics.as_ref().map(|s| match self.model {
            ShadingModel::Gouraud => s.vertex_shader_invocations,
            ShadingModel::Phong => s.fragment_shader_invocations,
        })
    }
}

/// Timestamp ticks and pipeline statistics read back, each where the adapter has them.
pub(crate) type QueryValues = (Option<Vec<u64>>, Option<Vec<[u64; 3]>>);

/// Query sets for `n` measured passes and the buffers their results come back through.
pub(crate) struct QueryReadback {
    pub timestamps: Option<wgpu::QuerySet>,
    pub statistics: Option<wgpu::QuerySet>,
    resolved: Vec<(wgpu::Buffer, wgpu::Buffer, u32)>,
    count: u32,
}

impl QueryReadback {
    pub fn new(device: &wgpu::Device, count: u32) -> Self {
        let features = device.features();
        let timestamps = features.contains(wgpu::Features::TIMESTAMP_QUERY).then(|| {
            device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2 * count,
            })
        });
        let statistics = features.contains(wgpu::Features::PIPELINE_STATISTICS_QUERY).then(|| {
            device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("pass statistics"),
                ty: wgpu::QueryType::PipelineStatistics(
                    wgpu::PipelineStatisticsTypes::VERTEX_SHADER_INVOCATIONS
                        | wgpu::PipelineStatisticsTypes::CLIPPER_PRIMITIVES_OUT
                        | wgpu::PipelineStatisticsTypes::FRAGMENT_SHADER_INVOCATIONS,
                ),
                count,
            })
        });
        let buffers = |values: u32| {
            let size = u64::from(values) * 8;
            let resolve = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("query resolve"),
                size,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let read = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("query readback"),
                size,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            (resolve, read, values)
        };
        let mut resolved = Vec::new();
        if timestamps.is_some() {
            resolved.push(buffers(2 * count));
        }
        if statistics.is_some() {
            resolved.push(buffers(3 * count));
        }
        QueryReadback { timestamps, statistics, resolved, count }
    }

    /// The timestamps around pass `k` (slots 2k and 2k + 1), where the adapter has them.
    pub fn timestamp_writes(&self, k: u32) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        self.timestamps.as_ref().map(|set| wgpu::RenderPassTimestampWrites {
            query_set: set,
            beginning_of_pass_write_index: Some(2 * k),
            end_of_pass_write_index: Some(2 * k + 1),
        })
    }

    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        let sets = [&self.timestamps, &self.statistics];
        let queries = [2 * self.count, self.count];
        let mut buffers = self.resolved.iter();
        for (set, n) in sets.iter().zip(queries) {
            if let Some(set) = set {
                let (resolve, read, values) = buffers.next().expect("a buffer per query set");
                encoder.resolve_query_set(set, 0..n, resolve, 0);
                encoder.copy_buffer_to_buffer(resolve, 0, read, 0, u64::from(*values) * 8);
            }
        }
    }

    /// Timestamp ticks (begin, end per pass) and each pass's statistics, each where the
    /// adapter has them.
    pub fn read(&self, device: &wgpu::Device) -> Result<QueryValues, GpuError> {
        let mut buffers = self.resolved.iter();
        let mut next = || -> Result<Vec<u64>, GpuError> {
            let (_, read, values) = buffers.next().expect("a buffer per query set");
            let bytes = super::readback::map_read(device, read, u64::from(*values) * 8, "query readback")?;
            Ok(bytes.chunks_exact(8).map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes"))).collect())
        };
        let timestamps = if self.timestamps.is_some() { Some(next()?) } else { None };
        let statistics = if self.statistics.is_some() {
            Some(next()?.chunks_exact(3).map(|v| [v[0], v[1], v[2]]).collect())
        } else {
            None
        };
        Ok((timestamps, statistics))
    }
}
