// Times the reference C++ analytical IK (franka_analytical_ik's franka_IK_EE, not
// shipped here: compare.sh takes the path of its header) on the poses ik_timing
// writes, so both are measured on the same poses in the same run.
//
// Input lines: 16 numbers of O_T_EE (column-major), q7, 7 numbers of q_actual.
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <vector>

#include FRANKA_IK_HEADER

struct Case {
    std::array<double, 16> pose;
    double q7;
    std::array<double, 7> q_actual;
};

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s POSES_FILE\n", argv[0]);
        return 2;
    }
    std::ifstream in(argv[1]);
    std::vector<Case> cases;
    Case c;
    while (true) {
        for (double& v : c.pose) in >> v;
        in >> c.q7;
        for (double& v : c.q_actual) in >> v;
        if (!in) break;
        cases.push_back(c);
    }
    if (cases.empty()) {
        std::fprintf(stderr, "%s: no poses read\n", argv[1]);
        return 1;
    }
    const int rounds = 20;
    std::size_t solved = 0;
    volatile double sink = 0.0;
    auto start = std::chrono::steady_clock::now();
    for (int r = 0; r < rounds; ++r) {
        for (const Case& k : cases) {
            auto q = franka_IK_EE(k.pose, k.q7, k.q_actual);
            for (const auto& s : q) {
                if (!std::isnan(s[0])) {
                    ++solved;
                    sink = sink + s[0];
                }
            }
        }
    }
    double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
    double calls = double(rounds) * double(cases.size());
    std::printf("{\"reference_ns_per_call\":%.1f,\"solutions_per_call\":%.3f,\"poses\":%zu}\n", ns / calls,
                double(solved) / calls, cases.size() * rounds);
    return 0;
}
