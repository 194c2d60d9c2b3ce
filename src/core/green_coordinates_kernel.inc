// The blocked Green coordinates kernel (see green_coordinates.cpp for the closed form it evaluates).
// Included by green_coordinates.cpp once per instruction set (through simd_lanes.h), inside a namespace that provides:
// kLanes (points per block), the vector type Vd and its mask type Mask, SEMCAGE_SIMD_KERNEL (the
// target attribute of the kernel) and SEMCAGE_SIMD_OP (that of its inline helpers), and the
// operations
//   set1 load store storeu            (load/store: 64-byte aligned; storeu: any address)
//   add sub mul div sqrt vmin vmax vabs  (div and sqrt may be off by an ulp or two)
//   fma(a, b, c) = a*b + c, fms(a, b, c) = a*b - c
//   exponent(x), mantissa(x)          (x = mantissa * 2^exponent, mantissa in [1, 2), x > 0 finite)
//   lt gt le mand mor                 (comparisons false on NaN; mask and, or)
//   select(m, a, b) = m ? a : b, bits(m) (lane bits)
// All arithmetic is double precision.

// ln(1 + N / D) for N >= 0, D > 0, as ln(N + D) - ln(D) from the exponents and mantissas of the
// two, so that the quotient is never formed: with m1, m2 in [1, 2) brought within a factor sqrt 2
// of each other (exactly, by a power of 2), ln(m1 / m2) = 2 atanh(s), s = (m1 - m2) / (m1 + m2),
// |s| <= 3 - 2 sqrt 2, where m1 - m2 is exact; 2 atanh(s) = 2s + s R(s^2) with the degree-7
// minimax polynomial of fdlibm's log (error below 2^-58). The rounding of N + D costs an ulp of
// the result, not of N / D: ample here, as L multiplies bounded factors.
SEMCAGE_SIMD_OP Vd log_ratio(Vd sum, Vd den) {
  const Vd e1 = exponent(sum), e2 = exponent(den);
  Vd m1 = mantissa(sum);
  const Vd m2 = mantissa(den);
  const Mask high = gt(m1, mul(set1(kSqrt2), m2)), low = lt(mul(set1(kSqrt2), m1), m2);
  m1 = select(high, mul(m1, set1(0.5)), select(low, add(m1, m1), m1));
  const Vd k = add(sub(e1, e2), select(high, set1(1.0), select(low, set1(-1.0), set1(0.0))));
  const Vd s = div(sub(m1, m2), add(m1, m2));
  const Vd z = mul(s, s);
  Vd R = fma(set1(kLg[6]), z, set1(kLg[5]));
  R = fma(R, z, set1(kLg[4]));
  R = fma(R, z, set1(kLg[3]));
  R = fma(R, z, set1(kLg[2]));
  R = fma(R, z, set1(kLg[1]));
  R = fma(R, z, set1(kLg[0]));
  R = mul(R, z);
  return fma(k, set1(kLn2Hi), fma(k, set1(kLn2Lo), fma(s, R, add(s, s))));
}

// 2 atan2(y, x), in (-2 pi, 2 pi]; y = +0 with x < 0 gives 2 pi. The arctangent is that of Cephes
// (S. L. Moshier, atan.c): t = min/max of |y| and |x| in [0, 1], reduced to r = (t - 1) / (t + 1)
// above 0.66, atan(r) = r + r z P(z) / Q(z) with z = r^2, a degree 4/5 rational function. Written
// for r = n / d and homogenised in (n^2, d^2), atan(n / d) = n (Q~ + n^2 P~) / (d Q~), so that
// with the octant (B + S atan(r), B a multiple of pi/4, S = ±1) it costs one division. x and y
// must be scaled so that max(|x|, |y|) is not far from 1 (d^10 is formed).
SEMCAGE_SIMD_OP Vd twice_atan2(Vd y, Vd x) {
  const Vd ay = vabs(y), ax = vabs(x);
  const Vd num = vmin(ay, ax), den = vmax(ay, ax);
  const Mask big = gt(num, mul(set1(0.66), den));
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
  const Mask swap = gt(ay, ax), negative = lt(x, set1(0.0));
  const Vd B0 = select(big, set1(kPiO4), set1(0.0));
  const Vd B1 = select(swap, sub(set1(kPiO2), B0), B0);
  const Vd S1 = select(swap, set1(-1.0), set1(1.0));
  const Vd B = select(negative, sub(set1(2.0 * kPiO2), B1), B1);
  const Vd S = select(negative, sub(set1(0.0), S1), S1);
  const Vd theta = div(fma(B, G, mul(S, A)), mul(G, set1(0.5)));  // 2 atan2(|y|, x)
  return select(lt(y, set1(0.0)), sub(set1(0.0), theta), theta);
}

SEMCAGE_SIMD_KERNEL
void compute_range(const Setup& s, KernelScratch& scratch, const MatrixX3d& P, GreenCoordinates& g,
                   std::ptrdiff_t begin, std::ptrdiff_t end) {
  constexpr int L = kLanes;
  constexpr std::size_t Lz = static_cast<std::size_t>(L);
  const std::size_t nc = s.vx.size();
  const Eigen::Index np = P.rows();
  double* const A = scratch.vertex.get();  // [vertex][x y z r][lane]
  double* const E = scratch.edge.get();    // [edge][a_a·a_b, L][lane]
  double* const acc = scratch.acc.get();   // [vertex][lane]: 4π φ
  double* const lane = scratch.lane.get();
  double* const staging = lane + 3 * L;
  double* const phi = g.phi.data();
  double* const psi = g.psi.data();
  const Vd zero = set1(0.0), quarter_pi = set1(1.0 / kFourPi);

  for (std::ptrdiff_t i = begin; i < end; i += L) {
    const int count = static_cast<int>(std::min<std::ptrdiff_t>(L, end - i));
    const unsigned valid = count >= 32 ? ~0u : (1u << count) - 1u;
    for (int l = 0; l < L; ++l) {  // short blocks repeat their last point
      const Eigen::Index r = static_cast<Eigen::Index>(i + std::min(l, count - 1));
      lane[l] = P(r, 0), lane[L + l] = P(r, 1), lane[2 * L + l] = P(r, 2);
    }
    const Vd X = load(lane), Y = load(lane + L), Z = load(lane + 2 * L);

    // Cage vertices: a_j = v_j - x and r_j = |a_j|.
    Vd rmin = set1(std::numeric_limits<double>::infinity());
    for (std::size_t j = 0; j < nc; ++j) {
      const Vd ax = sub(set1(s.vx[j]), X), ay = sub(set1(s.vy[j]), Y), az = sub(set1(s.vz[j]), Z);
      const Vd r = sqrt(fma(ax, ax, fma(ay, ay, mul(az, az))));
      double* a = A + 4 * Lz * j;
      store(a, ax);
      store(a + L, ay);
      store(a + 2 * L, az);
      store(a + 3 * L, r);
      store(acc + Lz * j, zero);
      rmin = vmin(rmin, r);
    }
    // Near a cage vertex, or a coordinate that is not finite: the scalar path for the whole point.
    unsigned reference = ~bits(gt(rmin, set1(s.near_vertex))) & valid;
    Mask bad = lt(zero, zero);  // lanes found near the cage below

    // Cage edges: a_a · a_b and L = ∫ ds / |ξ|, from the end where R + s does not cancel (as
    // edge_log in the scalar path: on the side where s_a + s_b has its sign, R + s directly when
    // it has no cancellation, else ρ² / (R - s), ρ from a cross product).
    for (std::size_t e = 0; e < s.edges.size(); ++e) {
      const EdgeRecord& edge = s.edges[e];
      const double* pa = A + 4 * Lz * static_cast<std::size_t>(edge.a);
      const double* pb = A + 4 * Lz * static_cast<std::size_t>(edge.b);
      const Vd ax = load(pa), ay = load(pa + L), az = load(pa + 2 * L), ra = load(pa + 3 * L);
      const Vd bx = load(pb), by = load(pb + L), bz = load(pb + 2 * L), rb = load(pb + 3 * L);
      const Vd ux = set1(edge.dir.x()), uy = set1(edge.dir.y()), uz = set1(edge.dir.z());
      const Vd sa = fma(ux, ax, fma(uy, ay, mul(uz, az)));
      const Vd sb = fma(ux, bx, fma(uy, by, mul(uz, bz)));
      const Vd dot = fma(ax, bx, fma(ay, by, mul(az, bz)));
      const Vd ssum = add(sa, sb), rsum = add(ra, rb);
      const Mask forward = le(zero, ssum);
      // The end used, written as if the edge ran from it: s' = s_a or -s_b.
      const Vd cx = select(forward, ax, bx), cy = select(forward, ay, by), cz = select(forward, az, bz);
      const Vd rc = select(forward, ra, rb), sc = select(forward, sa, sub(zero, sb));
      const Vd qx = fms(cy, uz, mul(cz, uy)), qy = fms(cz, ux, mul(cx, uz)), qz = fms(cx, uy, mul(cy, ux));
      const Vd rho2 = fma(qx, qx, fma(qy, qy, mul(qz, qz)));
      const Mask behind = lt(sc, zero);
      const Vd dn = select(behind, rho2, add(rc, sc));
      const Vd dd = select(behind, sub(rc, sc), set1(1.0));
      // L = ln(1 + N / D), N = l (R_a + R_b + |s_a + s_b|) dd, D = (R_a + R_b) dn.
      const Vd N = mul(mul(set1(edge.length), add(rsum, vabs(ssum))), dd), D = mul(rsum, dn);
      const Vd sum = add(N, D);
      bad = mor(bad, lt(D, set1(std::numeric_limits<double>::min())));
      bad = mor(bad, lt(set1(std::numeric_limits<double>::max()), sum));
      double* out = E + 2 * Lz * e;
      store(out, dot);
      store(out + L, log_ratio(sum, D));
    }

    // Cage triangles: Ω (the solid angle), ψ, and the corners' 4π φ.
    const Vd on_face = set1(s.on_face), near_face = set1(4.0 * s.on_face), scale3 = set1(s.inv_diag3);
    const Vd near_edge = set1(kNearEdge);
    for (std::size_t f = 0; f < s.faces.size(); ++f) {
      const FaceRecord& t = s.faces[f];
      double* const out = psi + static_cast<std::ptrdiff_t>(f) * np + i;
      if (t.degenerate) {
        if (count == L)
          storeu(out, zero);
        else
          for (int l = 0; l < count; ++l) out[l] = 0.0;
        continue;
      }
      const double* p0 = A + 4 * Lz * static_cast<std::size_t>(t.v[0]);
      const double* p1 = A + 4 * Lz * static_cast<std::size_t>(t.v[1]);
      const double* p2 = A + 4 * Lz * static_cast<std::size_t>(t.v[2]);
      const double* e0 = E + 2 * Lz * static_cast<std::size_t>(t.edge[0]);
      const double* e1 = E + 2 * Lz * static_cast<std::size_t>(t.edge[1]);
      const double* e2 = E + 2 * Lz * static_cast<std::size_t>(t.edge[2]);
      const Vd a0x = load(p0), a0y = load(p0 + L), a0z = load(p0 + 2 * L), r0 = load(p0 + 3 * L);
      const Vd a1x = load(p1), a1y = load(p1 + L), a1z = load(p1 + 2 * L), r1 = load(p1 + 3 * L);
      const Vd a2x = load(p2), a2y = load(p2 + L), a2z = load(p2 + 2 * L), r2 = load(p2 + 3 * L);
      const Vd L0 = load(e0 + L), L1 = load(e1 + L), L2 = load(e2 + L);
      const Vd h_raw = fma(set1(t.normal.x()), a0x, fma(set1(t.normal.y()), a0y, mul(set1(t.normal.z()), a0z)));
      const Vd abs_h = vabs(h_raw);
      const Vd h = select(le(abs_h, on_face), zero, h_raw);  // +0: the inner side
      // det[a0 a1 a2] = 2A h; den as in the scalar path (a_1·a_2 is edge 0's, and so on).
      const Vd r012 = mul(mul(r0, r1), r2);
      const Vd den = fma(load(e0), r0, fma(load(e1), r1, fma(load(e2), r2, r012)));
      const Vd y = mul(set1(t.twice_area), h);
      // Within (4 times) the snapping distance of the plane, or near the triangle's edges (y and den both small
      // against r0 r1 r2, where their rounding is amplified): the scalar path for the whole point.
      bad = mor(bad, le(abs_h, near_face));
      bad = mor(bad, lt(add(vabs(y), vabs(den)), mul(near_edge, r012)));
      const Vd omega = twice_atan2(mul(y, scale3), mul(den, scale3));
      const Vd d0 = fma(set1(t.m[0].x()), a1x, fma(set1(t.m[0].y()), a1y, mul(set1(t.m[0].z()), a1z)));
      const Vd d1 = fma(set1(t.m[1].x()), a2x, fma(set1(t.m[1].y()), a2y, mul(set1(t.m[1].z()), a2z)));
      const Vd d2 = fma(set1(t.m[2].x()), a0x, fma(set1(t.m[2].y()), a0y, mul(set1(t.m[2].z()), a0z)));
      const Vd single = sub(fma(d0, L0, fma(d1, L1, mul(d2, L2))), mul(vabs(h), vabs(omega)));
      if (count == L)
        storeu(out, mul(single, quarter_pi));
      else {
        store(staging, mul(single, quarter_pi));
        for (int l = 0; l < count; ++l) out[l] = staging[l];
      }
      const Vd d[3] = {d0, d1, d2};
      for (int k = 0; k < 3; ++k) {
        const Vd tangential = fma(set1(t.G[k][0]), L0, fma(set1(t.G[k][1]), L1, mul(set1(t.G[k][2]), L2)));
        const Vd gamma = mul(d[k], set1(t.gamma[k]));
        double* w = acc + Lz * static_cast<std::size_t>(t.v[k]);
        store(w, add(load(w), fms(gamma, omega, mul(h, tangential))));
      }
    }

    // Write the block's φ (column-major: a block is contiguous per column) and check it.
    Vd total = zero;
    for (std::size_t j = 0; j < nc; ++j) total = add(total, load(acc + Lz * j));
    reference |= ~bits(lt(vabs(total), set1(std::numeric_limits<double>::infinity()))) & valid;
    reference |= bits(bad) & valid;
    if (count == L) {
      for (std::size_t j = 0; j < nc; ++j)
        storeu(phi + static_cast<std::ptrdiff_t>(j) * np + i, mul(load(acc + Lz * j), quarter_pi));
    } else {
      for (std::size_t j = 0; j < nc; ++j) {
        store(staging, mul(load(acc + Lz * j), quarter_pi));
        for (int l = 0; l < count; ++l) phi[static_cast<std::ptrdiff_t>(j) * np + i + l] = staging[l];
      }
    }
    reference_lanes(s, scratch, P, g, i, reference);
  }
}
