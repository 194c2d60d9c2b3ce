// The blocked mean value coordinates kernel (see mean_value_coordinates.cpp for the method).
// Included by mean_value_coordinates.cpp once per instruction set (through simd_lanes.h), inside a namespace that
// provides: kLanes (points per block), the vector type Vd and its mask type Mask,
// SEMCAGE_SIMD_KERNEL (the target attribute of the kernel) and SEMCAGE_SIMD_OP (that of its inline
// helpers), and the operations
//   set1 load store storeu            (load/store: 64-byte aligned; storeu: any address)
//   add sub mul div sqrt rsqrt vmin vmax vabs  (div, sqrt and rsqrt may be off by an ulp or two)
//   fma(a, b, c) = a*b + c, fms(a, b, c) = a*b - c
//   lt gt mand                        (comparisons false on NaN; mask and)
//   select(m, a, b) = m ? a : b, masked_add(acc, m, a) = m ? acc + a : acc, bits(m) (lane bits)
// All arithmetic is double precision.

// Edge (a, b) for the block: C = u_a × u_b and θ = angle(u_a, u_b) = atan2(|C|, u_a · u_b),
// stored as C, θ / |C| and |C| (0 when θ is within asin(kNearEdge) of pi: a point near the edge).
//
// The arctangent is that of Cephes (S. L. Moshier, atan.c): t = min/max of |C| and |u_a · u_b|
// in [0, 1], reduced to r = (t - 1) / (t + 1) above 0.66, atan(r) = r + r z P(z) / Q(z) with
// z = r^2, a degree 4/5 rational function accurate to about 1 ulp. Written for r = n / d and
// homogenised in (n^2, d^2), atan(r) = n (Q~ + n^2 P~) / (d Q~), so that together with the octant
// (θ = B + S atan(r), B a multiple of pi/4, S = ±1) and the division by |C| the edge costs one
// division: θ / |C| = (B d Q~ + S n (Q~ + n^2 P~)) / (d Q~ |C|).
SEMCAGE_SIMD_OP void edge_terms(const double* ua, const double* ub, double* out) {
  constexpr int L = kLanes;
  const Vd ax = load(ua), ay = load(ua + L), az = load(ua + 2 * L);
  const Vd bx = load(ub), by = load(ub + L), bz = load(ub + 2 * L);
  const Vd cx = fms(ay, bz, mul(az, by));
  const Vd cy = fms(az, bx, mul(ax, bz));
  const Vd cz = fms(ax, by, mul(ay, bx));
  const Vd sn = sqrt(fma(cx, cx, fma(cy, cy, mul(cz, cz))));
  const Vd dt = fma(ax, bx, fma(ay, by, mul(az, bz)));

  const Vd adt = vabs(dt);
  const Vd num = vmin(sn, adt), den = vmax(sn, adt);
  const Mask big = gt(num, mul(set1(0.66), den));  // atan(t) = pi/4 + atan((t - 1) / (t + 1))
  const Vd n = select(big, sub(num, den), num), d = select(big, add(num, den), den);
  const Vd Z = mul(n, n), D = mul(d, d);
  const Vd D2 = mul(D, D), D3 = mul(D2, D), D4 = mul(D2, D2), D5 = mul(D4, D);
  Vd p = fma(set1(kAtanP[0]), Z, mul(set1(kAtanP[1]), D));
  p = fma(p, Z, mul(set1(kAtanP[2]), D2));
  p = fma(p, Z, mul(set1(kAtanP[3]), D3));
  p = fma(p, Z, mul(set1(kAtanP[4]), D4));
  Vd q = fma(set1(kAtanQ[0]), D, Z);
  q = fma(q, Z, mul(set1(kAtanQ[1]), D2));
  q = fma(q, Z, mul(set1(kAtanQ[2]), D3));
  q = fma(q, Z, mul(set1(kAtanQ[3]), D4));
  q = fma(q, Z, mul(set1(kAtanQ[4]), D5));
  const Vd A = mul(n, fma(Z, p, q)), G = mul(d, q);  // atan(n / d) = A / G
  // The octant: θ = B + S atan(n / d).
  const Mask swap = gt(sn, adt), negative = lt(dt, set1(0.0));
  const Vd B0 = select(big, set1(kPiO4), set1(0.0));
  const Vd B1 = select(swap, sub(set1(kPiO2), B0), B0);
  const Vd S1 = select(swap, set1(-1.0), set1(1.0));
  const Vd B = select(negative, sub(set1(2.0 * kPiO2), B1), B1);
  const Vd S = select(negative, sub(set1(0.0), S1), S1);
  store(out, cx);
  store(out + L, cy);
  store(out + 2 * L, cz);
  store(out + 3 * L, div(fma(B, G, mul(S, A)), mul(G, sn)));
  store(out + 4 * L, select(mand(negative, lt(sn, set1(kNearEdge))), set1(0.0), sn));
}

SEMCAGE_SIMD_KERNEL
void compute_range(const Setup& s, Scratch& scratch, const MatrixX3d& P, Weights& W, std::ptrdiff_t begin,
                   std::ptrdiff_t end, Progress& progress) {
  constexpr int L = kLanes;
  constexpr std::size_t Lz = static_cast<std::size_t>(L);
  const auto nc = static_cast<std::size_t>(s.nc);
  const Eigen::Index np = P.rows();
  double* const U = scratch.u.get();
  double* const E = scratch.e.get();
  double* const acc = scratch.w.get();
  double* const lane = scratch.lane.get();
  double* const staging = lane + 4 * L;
  double* const Wd = W.data();
  const Vd one = set1(1.0), zero = set1(0.0);

  for (std::ptrdiff_t i = begin; i < end; i += L) {
    const int count = static_cast<int>(std::min<std::ptrdiff_t>(L, end - i));
    const unsigned valid = count >= 32 ? ~0u : (1u << count) - 1u;
    unsigned reference = load_block(s, scratch, P, i, count, L);
    const Vd X = load(lane), Y = load(lane + L), Z = load(lane + 2 * L), margin = load(lane + 3 * L);

    // Cage vertices: u_j = (p_j - x) / d_j and 1 / d_j.
    Vd d2min = set1(std::numeric_limits<double>::infinity());
    for (std::size_t j = 0; j < nc; ++j) {
      const Vd vx = sub(set1(s.vx[j]), X), vy = sub(set1(s.vy[j]), Y), vz = sub(set1(s.vz[j]), Z);
      const Vd d2 = fma(vx, vx, fma(vy, vy, mul(vz, vz)));
      const Vd inv = rsqrt(d2);
      double* u = U + 4 * Lz * j;
      store(u, mul(vx, inv));
      store(u + L, mul(vy, inv));
      store(u + 2 * L, mul(vz, inv));
      store(u + 3 * L, inv);
      d2min = vmin(d2min, d2);
      store(acc + Lz * j, zero);
    }
    // On or near a cage vertex (the scalar path snaps within `snap`): all of it on the scalar path.
    reference |= ~bits(gt(d2min, set1(4.0 * s.snap * s.snap))) & valid;
    const unsigned watch = valid & ~reference;

    scratch.flagged.clear();
    const Vd sliver = set1(s.sliver), denominator = set1(s.denominator);
    for (const Chunk& chunk : s.chunks) {
      for (int k = chunk.edge_begin; k < chunk.edge_end; ++k) {
        const EdgeRecord& e = s.edges[static_cast<std::size_t>(k)];
        edge_terms(U + 4 * Lz * static_cast<std::size_t>(e.a), U + 4 * Lz * static_cast<std::size_t>(e.b),
                   E + 5 * Lz * static_cast<std::size_t>(e.slot));
      }
      for (int f = chunk.face_begin; f < chunk.face_end; ++f) {
        const FaceRecord& r = s.faces[static_cast<std::size_t>(f)];
        const double* e0 = E + 5 * Lz * static_cast<std::size_t>(r.slot[0]);
        const double* e1 = E + 5 * Lz * static_cast<std::size_t>(r.slot[1]);
        const double* e2 = E + 5 * Lz * static_cast<std::size_t>(r.slot[2]);
        const Vd c0x = load(e0), c0y = load(e0 + L), c0z = load(e0 + 2 * L);
        const Vd c1x = load(e1), c1y = load(e1 + L), c1z = load(e1 + 2 * L);
        const Vd c2x = load(e2), c2y = load(e2 + L), c2z = load(e2 + 2 * L);
        const Vd a0 = mul(load(e0 + 3 * L), set1(r.sign[0]));
        const Vd a1 = mul(load(e1 + 3 * L), set1(r.sign[1]));
        const Vd a2 = mul(load(e2 + 3 * L), set1(r.sign[2]));
        // 2 m = Σ θ_k n_k
        const Vd mx = fma(a0, c0x, fma(a1, c1x, mul(a2, c2x)));
        const Vd my = fma(a0, c0y, fma(a1, c1y, mul(a2, c2y)));
        const Vd mz = fma(a0, c0z, fma(a1, c1z, mul(a2, c2z)));
        double* const u0 = U + 4 * Lz * static_cast<std::size_t>(r.v[0]);
        double* const u1 = U + 4 * Lz * static_cast<std::size_t>(r.v[1]);
        double* const u2 = U + 4 * Lz * static_cast<std::size_t>(r.v[2]);
        const Vd det = fma(c0x, load(u0), fma(c0y, load(u0 + L), mul(c0z, load(u0 + 2 * L))));
        const Vd q0 = fma(c0x, mx, fma(c0y, my, mul(c0z, mz)));
        const Vd q1 = fma(c1x, mx, fma(c1y, my, mul(c1z, mz)));
        const Vd q2 = fma(c2x, mx, fma(c2y, my, mul(c2z, mz)));
        const Vd inv = div(one, det);
        const Vd w0 = mul(mul(q0, inv), load(u0 + 3 * L));
        const Vd w1 = mul(mul(q1, mul(inv, set1(r.lambda_sign[0]))), load(u1 + 3 * L));
        const Vd w2 = mul(mul(q2, mul(inv, set1(r.lambda_sign[1]))), load(u2 + 3 * L));
        // Well conditioned? (See kSliver.)
        const Vd s0 = load(e0 + 4 * L), s1 = load(e1 + 4 * L), s2 = load(e2 + 4 * L);
        const Vd p0 = mul(s1, s2), p1 = mul(s2, s0), p2 = mul(s0, s1);
        const Vd pmax = vmax(p0, vmax(p1, p2)), pmin = vmin(p0, vmin(p1, p2));
        const Vd h =
            fma(set1(r.normal[0]), sub(X, set1(r.origin[0])),
                fma(set1(r.normal[1]), sub(Y, set1(r.origin[1])), mul(set1(r.normal[2]), sub(Z, set1(r.origin[2])))));
        const Mask ok = mand(mand(gt(vabs(det), mul(sliver, pmax)), gt(pmin, denominator)), gt(vabs(h), margin));
        double* const w_0 = acc + Lz * static_cast<std::size_t>(r.v[0]);
        double* const w_1 = acc + Lz * static_cast<std::size_t>(r.v[1]);
        double* const w_2 = acc + Lz * static_cast<std::size_t>(r.v[2]);
        store(w_0, masked_add(load(w_0), ok, w0));
        store(w_1, masked_add(load(w_1), ok, w1));
        store(w_2, masked_add(load(w_2), ok, w2));
        const unsigned flagged = ~bits(ok) & watch;
        if (flagged != 0) scratch.flagged.emplace_back(f, flagged);
      }
    }
    reference = resolve_flagged(s, scratch, L, reference);

    // Normalise and write the block's rows (W is column-major: a block is contiguous per column).
    Vd sum = zero;
    for (std::size_t j = 0; j < nc; ++j) sum = add(sum, load(acc + Lz * j));
    const Vd asum = vabs(sum);
    reference |= ~bits(mand(lt(asum, set1(std::numeric_limits<double>::infinity())), gt(asum, zero))) & valid;
    const Vd scale = div(one, sum);
    if (count == L) {
      for (std::size_t j = 0; j < nc; ++j)
        storeu(Wd + static_cast<std::ptrdiff_t>(j) * np + i, mul(load(acc + Lz * j), scale));
    } else {
      for (std::size_t j = 0; j < nc; ++j) {
        store(staging, mul(load(acc + Lz * j), scale));
        for (int l = 0; l < count; ++l) Wd[static_cast<std::ptrdiff_t>(j) * np + i + l] = staging[l];
      }
    }
    reference_lanes(s, scratch, P, W, i, reference & valid);
    progress.add(count);
  }
}
