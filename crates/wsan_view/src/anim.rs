//! A whole run as an animated GIF: one frame every `every` of virtual time, shown for
//! `every / speedup` of real time, the last frame held so the loop pauses at the end.

use crate::picture::{raster, Geometry};
use crate::story::Story;
use crate::ViewError;

/// Default width of a GIF, pixels.
pub const DEFAULT_SIZE: u32 = 480;
/// Largest width of a GIF, pixels.
pub const MAX_SIZE: u32 = 2048;
/// Frames a GIF gets by default (plus the one at time 0).
pub const DEFAULT_FRAMES: u64 = 120;
/// Real seconds a GIF lasts by default.
pub const DEFAULT_SECONDS: f64 = 12.0;
/// Default bound on the number of frames.
pub const DEFAULT_MAX_FRAMES: u64 = 600;
/// The most actor drawings a GIF makes (frames × actors): each costs some tens of
/// microseconds, so 2·10⁶ is about a minute. Paths are bounded frame by frame (see
/// `picture`), actors cannot be.
pub const MAX_ACTOR_FRAMES: u64 = 2_000_000;
/// How long the last frame is held, centiseconds (at least).
const HOLD_CS: u16 = 150;

/// How a run is animated.
#[derive(Clone, Debug)]
pub struct Animation {
    /// Virtual time between frames, ns (`None`: the run's length / [`DEFAULT_FRAMES`]).
    pub every_ns: Option<u64>,
    /// Virtual seconds per real second (`None`: the whole run plays in about
    /// [`DEFAULT_SECONDS`], each frame for at least 20 ms).
    pub speedup: Option<f64>,
    /// Refuse to write more frames than this.
    pub max_frames: u64,
    /// Width in pixels.
    pub size: u32,
    /// What the cells show.
    pub layer: crate::picture::Layer,
    /// Where the sensors stand, for the coverage layer.
    pub sensing: Option<std::sync::Arc<crate::picture::Sensing>>,
    /// Whether the run's grid changed (the legend then names fallen trees).
    pub changes: bool,
}

/// The frame plan of a run `end_ns` long: frame times and the delay of each frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FramePlan {
    /// Virtual time between frames, ns.
    pub every_ns: u64,
    /// Frames: at 0, every, 2·every, … and the run's end.
    pub frames: u64,
    /// Real time each frame is shown, centiseconds.
    pub delay_cs: u16,
}

impl Animation {
    /// The frames for a run `end_ns` long, or why they cannot be made.
    pub fn plan(&self, end_ns: u64) -> Result<FramePlan, ViewError> {
        let every_ns = self
            .every_ns
            .unwrap_or_else(|| end_ns.div_ceil(DEFAULT_FRAMES).max(1_000_000));
        if every_ns == 0 {
            return Err(ViewError::NoInterval);
        }
        let frames = end_ns.div_ceil(every_ns) + 1;
        if frames > self.max_frames {
            return Err(ViewError::TooManyFrames {
                every_ns,
                frames,
                end_ns,
                max_frames: self.max_frames,
            });
        }
        let delay = match self.speedup {
            // By default the run plays in about DEFAULT_SECONDS, each frame for at least
            // the shortest delay viewers honour.
            None => (DEFAULT_SECONDS * 100.0 / (frames - 1).max(1) as f64)
                .round()
                .clamp(2.0, f64::from(u16::MAX)),
            Some(speedup) => {
                if !(speedup.is_finite() && speedup > 0.0) {
                    return Err(ViewError::Speedup(speedup));
                }
                let delay = (every_ns as f64 / 1e9 / speedup * 100.0).round();
                if delay < 2.0 && frames > 1 {
                    return Err(ViewError::FrameTooShort {
                        delay_ms: every_ns as f64 / 1e6 / speedup,
                        speedup,
                    });
                }
                if delay > f64::from(u16::MAX) {
                    return Err(ViewError::FrameTooLong {
                        delay_s: delay / 100.0,
                        speedup,
                    });
                }
                delay.max(2.0)
            }
        };
        Ok(FramePlan {
            every_ns,
            frames,
            delay_cs: delay as u16,
        })
    }
}

/// Encodes the run `story` tells (from its start) as a looping GIF; returns the bytes and
/// the frame plan used.
pub fn gif(
    mut story: Story<'_>,
    caption: &str,
    anim: &Animation,
) -> Result<(Vec<u8>, FramePlan), ViewError> {
    let end = story.end_ns();
    let plan = anim.plan(end)?;
    let actors = story.layout().actors.len() as u64;
    if plan.frames.saturating_mul(actors) > MAX_ACTOR_FRAMES {
        return Err(ViewError::TooManyActors {
            frames: plan.frames,
            actors,
            max: MAX_ACTOR_FRAMES,
        });
    }
    let (rows, cols) = (story.layout().rows, story.layout().cols);
    let geo = Geometry::for_run_to(
        rows,
        cols,
        anim.size,
        story.layout().actors.len(),
        anim.layer,
        anim.changes,
        end,
    )
    .with_sensing(anim.sensing.clone());
    let (w, h) = (geo.width as u16, geo.height as u16);
    let mut out = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut out, w, h, &[])
            .map_err(|e| ViewError::Render(format!("gif encoder: {e}")))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| ViewError::Render(format!("gif encoder: {e}")))?;
        let (wu, hu) = (usize::from(w), usize::from(h));
        let mut prev: Vec<u8> = Vec::new();
        let mut rgb = Vec::with_capacity(wu * hu * 3);
        let mut patch = Vec::new();
        for k in 0..plan.frames {
            let t = (k * plan.every_ns).min(end);
            let snap = story.advance_to(t)?;
            let pixmap = raster(snap, &geo, caption)?;
            rgb.clear();
            // Every pixel is opaque (the picture has a white ground), so premultiplied
            // RGBA is plain RGBA.
            for px in pixmap.data().chunks_exact(4) {
                rgb.extend_from_slice(&px[..3]);
            }
            // Only the rectangle that changed since the last frame is stored (each frame
            // keeps the one before it), with a palette of its own.
            let (x0, y0, x1, y1) = if prev.is_empty() {
                (0, 0, wu, hu)
            } else {
                changed(&prev, &rgb, wu, hu)
            };
            patch.clear();
            for y in y0..y1 {
                patch.extend_from_slice(&rgb[(y * wu + x0) * 3..(y * wu + x1) * 3]);
            }
            let mut frame = exact_palette((x1 - x0) as u16, (y1 - y0) as u16, &patch)
                .unwrap_or_else(|| {
                    // NeuQuant at its finest on the first, full frame, which holds the legend
                    // swatches every later frame keeps.
                    let speed = if k == 0 { 1 } else { 10 };
                    gif::Frame::from_rgb_speed((x1 - x0) as u16, (y1 - y0) as u16, &patch, speed)
                });
            frame.left = x0 as u16;
            frame.top = y0 as u16;
            frame.dispose = gif::DisposalMethod::Keep;
            frame.delay = if k + 1 == plan.frames {
                plan.delay_cs.max(HOLD_CS)
            } else {
                plan.delay_cs
            };
            enc.write_frame(&frame)
                .map_err(|e| ViewError::Render(format!("gif encoder: {e}")))?;
            tracing::debug!(target: "wsan_view", frame = k, t_ns = t, "gif frame");
            std::mem::swap(&mut prev, &mut rgb);
        }
    }
    Ok((out, plan))
}

/// A frame with the patch's own colours as its palette, if it has at most 256 of them.
fn exact_palette(w: u16, h: u16, rgb: &[u8]) -> Option<gif::Frame<'static>> {
    let mut colours: Vec<[u8; 3]> = Vec::new();
    let mut index = Vec::with_capacity(rgb.len() / 3);
    let mut last: Option<([u8; 3], u8)> = None;
    for px in rgb.chunks_exact(3) {
        let c = [px[0], px[1], px[2]];
        let i = match last {
            Some((lc, li)) if lc == c => li,
            _ => match colours.iter().position(|k| *k == c) {
                Some(i) => i as u8,
                None if colours.len() < 256 => {
                    colours.push(c);
                    (colours.len() - 1) as u8
                }
                None => return None,
            },
        };
        last = Some((c, i));
        index.push(i);
    }
    let palette: Vec<u8> = colours.concat();
    Some(gif::Frame::from_palette_pixels(w, h, index, palette, None))
}

/// The smallest rectangle `[x0, x1) x [y0, y1)` holding every pixel that differs between
/// two RGB images (1 x 1 at the origin when none does: a frame cannot be empty).
fn changed(a: &[u8], b: &[u8], w: usize, h: usize) -> (usize, usize, usize, usize) {
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    for y in 0..h {
        let (ra, rb) = (
            &a[y * w * 3..(y + 1) * w * 3],
            &b[y * w * 3..(y + 1) * w * 3],
        );
        if ra == rb {
            continue;
        }
        let first = (0..w)
            .find(|x| ra[x * 3..x * 3 + 3] != rb[x * 3..x * 3 + 3])
            .unwrap_or(0);
        let last = (0..w)
            .rev()
            .find(|x| ra[x * 3..x * 3 + 3] != rb[x * 3..x * 3 + 3])
            .unwrap_or(0);
        (x0, x1, y1) = (x0.min(first), x1.max(last + 1), y + 1);
        y0 = y0.min(y);
    }
    if x1 == 0 {
        (0, 0, 1, 1)
    } else {
        (x0, y0, x1, y1)
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_changed_rectangle_is_tight() {
        let (w, h) = (5, 4);
        let a = vec![0u8; w * h * 3];
        let mut b = a.clone();
        assert_eq!(changed(&a, &b, w, h), (0, 0, 1, 1));
        b[(w + 3) * 3] = 9; // (3, 1)
        b[(2 * w + 1) * 3 + 2] = 9; // (1, 2)
        assert_eq!(changed(&a, &b, w, h), (1, 1, 4, 3));
    }

    use super::*;

    fn anim(every_s: Option<f64>, speedup: Option<f64>) -> Animation {
        Animation {
            changes: false,
            layer: Default::default(),
            sensing: None,
            every_ns: every_s.map(|s| (s * 1e9) as u64),
            speedup,
            max_frames: DEFAULT_MAX_FRAMES,
            size: DEFAULT_SIZE,
        }
    }

    #[test]
    fn default_plan_plays_the_run_in_about_twelve_seconds() {
        let p = anim(None, None).plan(240_000_000_000).expect("plan");
        assert_eq!(p.every_ns, 2_000_000_000);
        assert_eq!(p.frames, 121);
        assert_eq!(p.delay_cs, 10);
    }

    #[test]
    fn frames_cover_the_end_and_bad_plans_are_refused() {
        let p = anim(Some(10.0), Some(100.0))
            .plan(95_000_000_000)
            .expect("plan");
        assert_eq!((p.frames, p.delay_cs), (11, 10));
        assert_eq!(anim(None, None).plan(0).expect("plan").frames, 1);
        // A run of 50 ms still animates by default: 51 frames of 1 ms, each shown 0.24 s.
        let short = anim(None, None).plan(50_000_000).expect("plan");
        assert_eq!((short.frames, short.delay_cs), (51, 24));
        assert!(
            anim(Some(0.01), None).plan(240_000_000_000).is_err(),
            "too many frames"
        );
        assert!(
            anim(Some(1.0), Some(1000.0)).plan(60_000_000_000).is_err(),
            "too fast"
        );
        assert!(anim(Some(1.0), Some(0.0)).plan(60_000_000_000).is_err());
        assert!(
            anim(Some(1000.0), Some(0.001))
                .plan(60_000_000_000)
                .is_err(),
            "too slow"
        );
    }
}
