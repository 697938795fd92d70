//! SPIR-V compiled from `glsl/` by `build.rs` and embedded in the binary.

/// Forces 4-byte alignment on embedded bytes so they can be viewed as SPIR-V words in place.
#[repr(C, align(4))]
pub struct AlignedBytes<B: ?Sized>(pub B);

pub struct Spirv {
    /// The GLSL file it came from, e.g. `nd_buffer.vert`.
    pub name: &'static str,
    pub bytes: &'static AlignedBytes<[u8]>,
}

impl Spirv {
    pub fn words(&self) -> &'static [u32] {
        bytemuck::cast_slice(&self.bytes.0)
    }
}

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_spirv_is_aligned_and_has_the_magic_number() {
        for spirv in [&ND_BUFFER_VERT, &ND_FRONT_FRAG, &ND_BACK_FRAG] {
            let words = spirv.words();
            assert_eq!(words[0], 0x0723_0203, "{} is not SPIR-V", spirv.name);
        }
    }
}
