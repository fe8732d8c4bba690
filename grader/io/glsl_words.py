"""Words a GLSL program cannot use as the name of a uniform, an attribute or a struct field.

A profile that maps a quantity to one of them (``material.diffuse = "vec3"``, ``position =
"main"``) names a variable no program can declare, so every student's check would fail on a
uniform that stays 0; io/profiles.py refuses it when the profile is loaded.  The sets are
the keywords and words reserved for future use that every GLSL version from 1.30 (and ES
3.00) shares, the basic and opaque type names, and the built-in functions, which a uniform of
the same name would hide (a shader calling ``texture()`` or ``normalize()`` could no longer
compile).  A struct field may share a function's name, not a keyword's or a type's.  Names
starting ``gl_`` are the profile loader's own rule.
"""
from __future__ import annotations

# Keywords and reserved words of GLSL 1.30 to 4.60 and ES 3.00 alike: the 4.x-only keywords
# (sample, patch, buffer, shared, subroutine, ...) are names a GLSL 3.30 shader may declare.
_KEYWORDS = """
const uniform attribute varying layout centroid flat smooth noperspective invariant break continue
do for while switch case default if else in out inout true false discard return lowp mediump highp
precision struct void bool int uint float double common partition active asm class union enum
typedef template this packed goto inline noinline volatile public static extern external interface
long short half fixed unsigned superp input output filter sizeof cast namespace using row_major
"""

_TYPES = " ".join(
    [f"{p}vec{n}" for p in ("", "d", "b", "i", "u") for n in (2, 3, 4)]
    + [f"{p}mat{a}" for p in ("", "d") for a in ("2", "3", "4")]
    + [f"{p}mat{a}x{b}" for p in ("", "d") for a in (2, 3, 4) for b in (2, 3, 4)]
    + [f"{p}{kind}{shape}" for p in ("", "i", "u") for kind in ("sampler", "image")
       for shape in ("1D", "2D", "3D", "Cube", "2DRect", "1DArray", "2DArray", "CubeArray", "Buffer", "2DMS",
                     "2DMSArray")]
    + [f"sampler{shape}Shadow" for shape in ("1D", "2D", "Cube", "2DRect", "1DArray", "2DArray", "CubeArray")]
    + ["sampler", "samplerShadow", "subpassInput", "isubpassInput", "usubpassInput", "subpassInputMS",
       "samplerExternalOES", "sampler2DShadow"]
)

_FUNCTIONS = """
radians degrees sin cos tan asin acos atan sinh cosh tanh asinh acosh atanh pow exp log exp2 log2
sqrt inversesqrt abs sign floor trunc round roundEven ceil fract mod modf min max clamp mix step
smoothstep isnan isinf floatBitsToInt floatBitsToUint intBitsToFloat uintBitsToFloat fma frexp
ldexp packUnorm2x16 packSnorm2x16 packUnorm4x8 packSnorm4x8 unpackUnorm2x16 unpackSnorm2x16
unpackUnorm4x8 unpackSnorm4x8 packHalf2x16 unpackHalf2x16 packDouble2x32 unpackDouble2x32 length
distance dot cross normalize ftransform faceforward reflect refract matrixCompMult outerProduct
transpose determinant inverse lessThan lessThanEqual greaterThan greaterThanEqual equal notEqual
any all not uaddCarry usubBorrow umulExtended imulExtended bitfieldExtract bitfieldInsert
bitfieldReverse bitCount findLSB findMSB textureSize textureQueryLod textureQueryLevels
textureSamples texture textureProj textureLod textureOffset texelFetch texelFetchOffset
textureProjOffset textureLodOffset textureProjLod textureProjLodOffset textureGrad
textureGradOffset textureProjGrad textureProjGradOffset textureGather textureGatherOffset
textureGatherOffsets texture1D texture1DProj texture1DLod texture1DProjLod texture2D
texture2DProj texture2DLod texture2DProjLod texture3D texture3DProj texture3DLod texture3DProjLod
textureCube textureCubeLod shadow1D shadow2D shadow1DProj shadow2DProj shadow1DLod shadow2DLod
shadow1DProjLod shadow2DProjLod atomicCounterIncrement atomicCounterDecrement atomicCounter
atomicAdd atomicMin atomicMax atomicAnd atomicOr atomicXor atomicExchange atomicCompSwap imageSize
imageSamples imageLoad imageStore imageAtomicAdd imageAtomicMin imageAtomicMax imageAtomicAnd
imageAtomicOr imageAtomicXor imageAtomicExchange imageAtomicCompSwap EmitStreamVertex
EndStreamPrimitive EmitVertex EndPrimitive dFdx dFdy dFdxFine dFdyFine dFdxCoarse dFdyCoarse fwidth
fwidthFine fwidthCoarse interpolateAtCentroid interpolateAtSample interpolateAtOffset noise1 noise2
noise3 noise4 barrier memoryBarrier memoryBarrierAtomicCounter memoryBarrierBuffer
memoryBarrierShared memoryBarrierImage groupMemoryBarrier subpassLoad anyInvocation
allInvocations allInvocationsEqual main
"""

KEYWORDS = frozenset(_KEYWORDS.split())
TYPES = frozenset(_TYPES.split())
FUNCTIONS = frozenset(_FUNCTIONS.split())


def reserved(word: str, field: bool = False) -> str | None:
    """What ``word`` is to GLSL when a program cannot declare a variable (``field``: a struct
    field) of that name, else None."""
    if word in KEYWORDS:
        return "a GLSL keyword"
    if word in TYPES:
        return "a GLSL type"
    if field:
        return None
    if word == "main":
        return "the name of every shader's entry point"
    if word in FUNCTIONS:
        return "a GLSL built-in function"
    return None
