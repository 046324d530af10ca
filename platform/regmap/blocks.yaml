# rtgs-vp shared-memory block layouts: the single source of truth for C and C++.
# The build generates from this file (rtgs-blocks-gen):
#   - build/.../generated/rtgs/rtgs_blocks.h : C structs, offset/size macros and one X-macro
#     field list per block; the C driver and user programs include it, and the firmware's C++
#     structs static_assert every field against it (firmware/include/rtgs/firmware/*.hpp),
#   - docs/block-layouts.md                 : the layouts page (a test checks it is current).
# All blocks are little-endian; offsets are bytes from the block's start. Types: u32, i32, u64,
# i64, f32, f64, u8; `count` makes an array. The generator checks that every field is naturally
# aligned, that there are no holes, and that the sum matches `size`.
version: 1

blocks:
  - name: flag
    desc: "One flag buffer (Input_done, gradient_ready, pruning_done) at FLAGS.base + the flag's offset (rtgs_regs.h). The writer writes the payload words first and `seq` last; a reader takes the flag when `seq` equals the frame's sequence number (sequences start at 1)."
    size: 16
    fields:
      - {name: seq, type: u32, desc: "sequence number of the frame (FRAME_SEQ); written last"}
      - {name: frame_id, type: u32, desc: "frame id of RTGS_execute"}
      - {name: iteration, type: u32, desc: "iteration of the frame"}
      - {name: value, type: u32, desc: "flag-specific value (0)"}

  - name: pose_block
    magic: 0x53505452   # "RTPS"
    desc: "pose_buffer of RTGS_execute: the pose being tracked and what the Pose Unit reports back."
    size: 160
    fields:
      - {name: magic, type: u32, desc: "RTGS_POSE_BLOCK_MAGIC"}
      - {name: iterations, type: u32, desc: "tracking iterations done on this frame"}
      - {name: converged, type: u32, desc: "1 when tracking converged"}
      - {name: reserved, type: u32}
      - {name: T_cw, type: f32, count: 16, desc: "world-to-camera pose, row-major"}
      - {name: exp_a, type: f32, desc: "exposure gain"}
      - {name: exp_b, type: f32, desc: "exposure offset"}
      - {name: tau, type: f32, count: 6, desc: "tracking: last step applied (rho, theta)"}
      - {name: loss, type: f32, desc: "loss of the last iteration"}
      - {name: grad_tau, type: f32, count: 6, desc: "mapping view: dL/dtau (zero unless FRAME_FLAGS bit 4)"}
      - {name: grad_a, type: f32, desc: "mapping view: dL/da"}
      - {name: grad_b, type: f32, desc: "mapping view: dL/db"}
      - {name: pad, type: f32, count: 3}

  - name: observation_header
    magic: 0x424F5452   # "RTOB"
    desc: "image_data of RTGS_execute. The header is followed by the colour (3 planes), then the depth plane (flags bit 0), then the edge plane (flags bit 1); each plane w*h f32, row-major."
    size: 16
    fields:
      - {name: magic, type: u32, desc: "RTGS_OBSERVATION_HEADER_MAGIC"}
      - {name: w, type: u32, desc: "width in pixels"}
      - {name: h, type: u32, desc: "height in pixels"}
      - {name: flags, type: u32, desc: "bit 0 depth plane present, bit 1 edge plane present"}

  - name: store_header
    magic: 0x47535452   # "RTSG"
    desc: "The 3D Gaussian store (the map in DRAM). The header is followed by one f32 array per parameter group, n elements each, in this order (the parameter groups): xyz means (3), SH DC f_dc (3), SH rest f_rest (3 * ((d+1)^2 - 1) for degree d), opacity logit (1), log-scaling (3; isotropic: 1), rotation quaternion (4)."
    size: 16
    fields:
      - {name: magic, type: u32, desc: "RTGS_STORE_HEADER_MAGIC"}
      - {name: n, type: u32, desc: "Gaussians"}
      - {name: sh_degree, type: u32, desc: "spherical-harmonics degree (0..3)"}
      - {name: isotropic, type: u32, desc: "1: one scale per Gaussian"}

  - name: projected_header
    magic: 0x4A505452   # "RTPJ"
    desc: "sorted_gaussians of RTGS_execute (written by the SMs' preprocessing and sorting). The header is followed by n projected records, the tile lists (keys u32 Gaussian ids; tiles in order, each sorted by depth), grid_x*grid_y [begin, end) u32 pairs, then, when sub_per_tile > 0, grid_x*grid_y*sub_per_tile+1 u32 subtile-list offsets and sub_keys u32 ids."
    size: 136
    fields:
      - {name: magic, type: u32, desc: "RTGS_PROJECTED_HEADER_MAGIC"}
      - {name: n, type: u32, desc: "Gaussians (projected records)"}
      - {name: keys, type: u32, desc: "tile-list entries"}
      - {name: grid_x, type: u32, desc: "tiles across"}
      - {name: grid_y, type: u32, desc: "tiles down"}
      - {name: tile, type: u32, desc: "tile size in pixels"}
      - {name: width, type: u32}
      - {name: height, type: u32}
      - {name: fx, type: f32}
      - {name: fy, type: f32}
      - {name: cx, type: f32}
      - {name: cy, type: f32}
      - {name: T_cw, type: f32, count: 16, desc: "pose projected for, row-major"}
      - {name: store_addr, type: u64, desc: "the Gaussian store the block was projected from"}
      - {name: dilation, type: f32, desc: "low-pass dilation used (the PEs use the same)"}
      - {name: sub_keys, type: u32, desc: "subtile-list entries (0: none)"}
      - {name: sub_per_tile, type: u32, desc: "subtiles per tile of the subtile lists (0: none)"}
      - {name: pad, type: u32}

  - name: projected_record
    desc: "One projected 2D Gaussian of the sorted-Gaussian block, by Gaussian id."
    size: 48
    fields:
      - {name: mean2d, type: f32, count: 2, desc: "pixel position"}
      - {name: conic, type: f32, count: 3, desc: "inverse 2D covariance (a, b, c)"}
      - {name: opacity, type: f32}
      - {name: depth, type: f32, desc: "view-space depth"}
      - {name: rgb, type: f32, count: 3, desc: "colour from the SH for this view"}
      - {name: radius, type: i32, desc: "screen radius in pixels (0: culled)"}
      - {name: pad, type: u32}

  - name: stats_header
    magic: 0x54535452   # "RTST"
    desc: "The statistics block (STATS_ADDR), written when the frame ends; the iteration records follow it, then the frame outputs at outputs_offset (each array 64-byte aligned, in bit order: 1 n_touched u32 per Gaussian, 2 radius i32 per Gaussian, 4 |dL/dmean2D| f32 per Gaussian, 8 depth f32 per pixel, 16 opacity f32 per pixel)."
    size: 64
    fields:
      - {name: magic, type: u32, desc: "RTGS_STATS_HEADER_MAGIC"}
      - {name: frame_id, type: u32}
      - {name: seq, type: u32}
      - {name: records, type: u32, desc: "iteration records written"}
      - {name: gaussians, type: u32}
      - {name: width, type: u32}
      - {name: height, type: u32}
      - {name: outputs, type: u32, desc: "output bits present"}
      - {name: outputs_offset, type: u64, desc: "where the outputs start"}
      - {name: frame_loss, type: f64}
      - {name: energy_j, type: f64, desc: "modelled energy of the frame"}
      - {name: reserved, type: u64}

  - name: iteration_stats
    desc: "One record per iteration, at sizeof(stats_header) + i * sizeof(iteration_stats)."
    size: 112
    fields:
      - {name: iteration, type: u32}
      - {name: flags, type: u32, desc: "bit 0 keyframe, bit 1 render only"}
      - {name: cycles, type: u64, desc: "the iteration on the units"}
      - {name: re_cycles, type: u64}
      - {name: gmu_cycles, type: u64}
      - {name: pe_cycles, type: u64}
      - {name: pose_cycles, type: u64}
      - {name: memory_stall_cycles, type: u64}
      - {name: intersections, type: u64}
      - {name: fragments_visited, type: u64}
      - {name: fragments_blended, type: u64}
      - {name: loss, type: f64}
      - {name: energy_j, type: f64}
      - {name: pixels, type: u64, desc: "pixels rendered"}
      - {name: early_terminated, type: u64, desc: "of which stopped before their list's end"}

  - name: optimizer_header
    magic: 0x504F5452   # "RTOP"
    desc: "The optimiser state block (OPT_ADDR): the Gaussians' Adam state. The first moments follow at sizeof(optimizer_header) as a Gaussian store image, the second moments right after them."
    size: 256
    fields:
      - {name: magic, type: u32, desc: "RTGS_OPTIMIZER_HEADER_MAGIC"}
      - {name: version, type: u32, desc: "1"}
      - {name: gaussians, type: u32}
      - {name: sh_degree, type: u32}
      - {name: isotropic, type: u32}
      - {name: initialized, type: u32, desc: "0: no moments yet"}
      - {name: reserved, type: u32, count: 2}
      - {name: steps, type: i64, count: 6, desc: "Adam steps per parameter group"}
      - {name: lr, type: f64, count: 6, desc: "learning rate per parameter group"}
      - {name: beta1, type: f64}
      - {name: beta2, type: f64}
      - {name: eps, type: f64}
      - {name: pad, type: u8, count: 104}
