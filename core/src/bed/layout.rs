//! How a bed is laid out: one species from the floor up ([`BedLayout::Uniform`]), or a
//! coarse substrate under a fine surface layer ([`BedLayout::Graded`]), the layer wall to
//! wall or narrower, lying on the substrate or inlaid in it, lowered as a block or poured
//! level.
//!
//! The rules a layout obeys are stated once, here ([`LayoutError`], one variant per rule):
//! [`BedLayout::check`] applies the rules that depend on the bed's other parameters, and
//! [`BedLayout::from_fields`] the rules of its flat form ([`LayoutFields`], the fields of
//! a saved [`BedParams`](super::BedParams)). The rules of the lattice's geometry (room for
//! an inlaid layer's shoulders) are checked as the lattice is laid out.

use core::fmt;

/// The layout of a bed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum BedLayout {
    /// Every sphere of the fine sand (the default).
    #[default]
    Uniform,
    /// A coarse substrate under a fine surface layer.
    Graded(Graded),
}

/// A graded bed: the lowest `count − surface_count` spheres are a substrate of spheres
/// `substrate_grain` times larger (similarity-scaled sand,
/// [`Material::coarse_grained`](crate::material::Material::coarse_grained)) under a
/// surface layer of `surface_count` spheres of the fine sand: the rover meets fine sand,
/// the depth below costs fewer spheres.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Graded {
    /// Radius factor F of the substrate's spheres over the fine ones.
    pub substrate_grain: f64,
    /// Spheres of the fine surface layer.
    pub surface_count: u32,
    /// How wide the fine layer is and how it meets the substrate beside it.
    pub span: SurfaceSpan,
    /// Pour the fine layer onto the settled substrate to a level top instead of lowering
    /// it as a block of equal rows. Each column of the layer's lattice is filled from the
    /// substrate under it up to one common height, so deeper where the substrate is low:
    /// the layer's top does not copy the substrate's waves (a coarse diameter high in a
    /// loose coarse lattice).
    pub level: bool,
}

/// The width of a graded bed's fine surface layer and what lies beside it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SurfaceSpan {
    /// The layer spans the box from wall to wall.
    WallToWall,
    /// The layer is `width` wide (m), centred, and lies on the substrate as a plateau
    /// with free edges; the substrate fills the box around and below it.
    Plateau {
        /// Width of the layer (m).
        width: f64,
    },
    /// The layer is `width` wide (m), centred, and inlaid in a pocket of the substrate,
    /// whose top rows rise beside it as shoulders to its height. The shoulder spheres
    /// come out of the substrate's spheres.
    Inlaid {
        /// Width of the layer and its pocket (m).
        width: f64,
    },
}

/// A rule of a bed's layout broken (one variant per rule).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum LayoutError {
    /// The substrate's radius factor must be finite and above (1 + spread)/(1 − spread),
    /// so that the species' radius ranges stay apart.
    SubstrateGrain,
    /// The surface layer must hold at least one sphere and fewer than the bed's (the rest
    /// is the substrate).
    SurfaceCount,
    /// A surface layer narrower than the box must be finite, above 0 and below the box's
    /// width.
    SurfaceWidth,
    /// A surface layer narrower than the box must be at least two lattice columns of its
    /// spheres wide.
    NarrowSurface,
    /// An inlaid surface layer needs a width below the box's: a wall-to-wall layer has no
    /// shoulders.
    InlaidWallToWall,
    /// A uniform bed has no surface layer: no surface count, width, inlay or level fill.
    UniformSurface,
    /// An inlaid layer needs whole substrate lattice columns beside its pocket for the
    /// shoulders.
    NoShoulderRoom,
    /// An inlaid layer needs enough substrate spheres for its shoulders and a full
    /// substrate row under the pocket.
    ShoulderSpheres,
}

impl fmt::Display for LayoutError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            LayoutError::SubstrateGrain => {
                "the substrate's radius factor must be finite and separate the species (F > (1 + spread) / (1 - spread))"
            }
            LayoutError::SurfaceCount => {
                "the surface layer must hold at least 1 sphere and fewer than the bed (the rest is the substrate)"
            }
            LayoutError::SurfaceWidth => {
                "the surface layer's width must be finite, positive and below the box's"
            }
            LayoutError::NarrowSurface => {
                "the surface layer's width must hold at least two lattice columns of its spheres"
            }
            LayoutError::InlaidWallToWall => {
                "an inlaid surface layer needs a width below the box's (a pocket)"
            }
            LayoutError::UniformSurface => {
                "a surface layer (its spheres, width, inlay or level fill) needs a graded bed"
            }
            LayoutError::NoShoulderRoom => {
                "no room beside the inlaid layer's pocket for the substrate's shoulders"
            }
            LayoutError::ShoulderSpheres => {
                "too few substrate spheres for the shoulders and a full row under the pocket"
            }
        })
    }
}

impl core::error::Error for LayoutError {}

impl Graded {
    /// A substrate of spheres `substrate_grain` times larger under a wall-to-wall layer of
    /// `surface_count` fine spheres, lowered as a block.
    pub const fn new(substrate_grain: f64, surface_count: u32) -> Self {
        Graded {
            substrate_grain,
            surface_count,
            span: SurfaceSpan::WallToWall,
            level: false,
        }
    }

    /// The same layer `width` wide, centred, as a plateau on the substrate.
    #[must_use]
    pub const fn plateau(self, width: f64) -> Self {
        Graded {
            span: SurfaceSpan::Plateau { width },
            ..self
        }
    }

    /// The same layer `width` wide, inlaid in a pocket of the substrate.
    #[must_use]
    pub const fn inlaid(self, width: f64) -> Self {
        Graded {
            span: SurfaceSpan::Inlaid { width },
            ..self
        }
    }

    /// The same layer poured level onto the settled substrate.
    #[must_use]
    pub const fn poured_level(self) -> Self {
        Graded {
            level: true,
            ..self
        }
    }
}

impl From<Graded> for BedLayout {
    fn from(g: Graded) -> Self {
        BedLayout::Graded(g)
    }
}

impl SurfaceSpan {
    /// Width of a layer narrower than the box (m), `None` from wall to wall.
    pub fn width(&self) -> Option<f64> {
        match *self {
            SurfaceSpan::WallToWall => None,
            SurfaceSpan::Plateau { width } | SurfaceSpan::Inlaid { width } => Some(width),
        }
    }
}

impl BedLayout {
    /// The graded bed's layers, `None` for a uniform bed.
    pub fn graded(&self) -> Option<&Graded> {
        match self {
            BedLayout::Uniform => None,
            BedLayout::Graded(g) => Some(g),
        }
    }

    /// True for a graded bed.
    pub fn is_graded(&self) -> bool {
        self.graded().is_some()
    }

    /// The substrate's radius factor: 1 for a uniform bed.
    pub fn substrate_grain(&self) -> f64 {
        self.graded().map_or(1.0, |g| g.substrate_grain)
    }

    /// Spheres of the fine surface layer: 0 for a uniform bed.
    pub fn surface_count(&self) -> u32 {
        self.graded().map_or(0, |g| g.surface_count)
    }

    /// The graded bed's fine layer is inlaid between shoulders.
    pub fn is_inlaid(&self) -> bool {
        matches!(
            self.graded().map(|g| g.span),
            Some(SurfaceSpan::Inlaid { .. })
        )
    }

    /// The graded bed's fine layer is poured level.
    pub fn is_level(&self) -> bool {
        self.graded().is_some_and(|g| g.level)
    }

    /// Check the layout against the bed of `count` spheres in a box `width` wide with
    /// radius spread `radius_spread`.
    ///
    /// # Errors
    /// [`LayoutError::SubstrateGrain`], [`LayoutError::SurfaceCount`] or
    /// [`LayoutError::SurfaceWidth`] for a graded bed breaking that rule.
    pub fn check(&self, count: u32, width: f64, radius_spread: f64) -> Result<(), LayoutError> {
        let Some(g) = self.graded() else {
            return Ok(());
        };
        let f = g.substrate_grain;
        let spread = (1.0 + radius_spread) / (1.0 - radius_spread);
        if !(f.is_finite() && f > spread) {
            return Err(LayoutError::SubstrateGrain);
        }
        if !(g.surface_count >= 1 && g.surface_count < count) {
            return Err(LayoutError::SurfaceCount);
        }
        match g.span.width() {
            Some(w) if !(w.is_finite() && w > 0.0 && w < width) => Err(LayoutError::SurfaceWidth),
            _ => Ok(()),
        }
    }

    /// The layout of its flat form: a substrate factor of 1 is a uniform bed, any other a
    /// graded one; a surface width of 0 spans the box.
    ///
    /// # Errors
    /// [`LayoutError::UniformSurface`] for surface fields in a uniform bed,
    /// [`LayoutError::InlaidWallToWall`] for an inlaid layer without a width.
    ///
    /// # Examples
    /// ```
    /// use hop_core::bed::{BedLayout, Graded, LayoutError, LayoutFields};
    /// let fields = LayoutFields { substrate_grain: 3.0, surface_count: 800, surface_width: 0.1, ..LayoutFields::default() };
    /// assert_eq!(BedLayout::from_fields(fields), Ok(Graded::new(3.0, 800).plateau(0.1).into()));
    /// assert_eq!(BedLayout::from_fields(fields).map(LayoutFields::from), Ok(fields));
    /// let uniform = LayoutFields { surface_level: true, ..LayoutFields::default() };
    /// assert_eq!(BedLayout::from_fields(uniform), Err(LayoutError::UniformSurface));
    /// ```
    pub fn from_fields(f: LayoutFields) -> Result<Self, LayoutError> {
        if f.substrate_grain == 1.0 {
            if f == LayoutFields::default() {
                return Ok(BedLayout::Uniform);
            }
            return Err(LayoutError::UniformSurface);
        }
        let width = f.surface_width;
        let span = match (width == 0.0, f.surface_inlaid) {
            (true, true) => return Err(LayoutError::InlaidWallToWall),
            (true, false) => SurfaceSpan::WallToWall,
            (false, false) => SurfaceSpan::Plateau { width },
            (false, true) => SurfaceSpan::Inlaid { width },
        };
        Ok(BedLayout::Graded(Graded {
            substrate_grain: f.substrate_grain,
            surface_count: f.surface_count,
            span,
            level: f.surface_level,
        }))
    }
}

/// A bed's layout as flat fields, each with its default for a uniform bed: the form a
/// saved [`BedParams`](super::BedParams) holds it in (a field at its default is left out).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayoutFields {
    /// Radius factor of the substrate (1: a uniform bed).
    pub substrate_grain: f64,
    /// Spheres of the fine surface layer (0 in a uniform bed).
    pub surface_count: u32,
    /// Width of the fine surface layer (m; 0: the whole box).
    pub surface_width: f64,
    /// The fine layer is inlaid between shoulders.
    pub surface_inlaid: bool,
    /// The fine layer is poured level.
    pub surface_level: bool,
}

impl Default for LayoutFields {
    fn default() -> Self {
        LayoutFields {
            substrate_grain: 1.0,
            surface_count: 0,
            surface_width: 0.0,
            surface_inlaid: false,
            surface_level: false,
        }
    }
}

impl From<BedLayout> for LayoutFields {
    fn from(layout: BedLayout) -> Self {
        match layout {
            BedLayout::Uniform => LayoutFields::default(),
            BedLayout::Graded(g) => LayoutFields {
                substrate_grain: g.substrate_grain,
                surface_count: g.surface_count,
                surface_width: g.span.width().unwrap_or(0.0),
                surface_inlaid: matches!(g.span, SurfaceSpan::Inlaid { .. }),
                surface_level: g.level,
            },
        }
    }
}
