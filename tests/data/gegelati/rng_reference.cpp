// Reference outputs of the C++ random numbers the application uses (compiled with g++,
// libstdc++), printed with 17 significant digits: std::mt19937_64 / std::mt19937, Gegelati
// 1.4's Mutator::uniform_real_distribution / uniform_int_distribution (deterministicRandom.h,
// as Mutator::RNG::getDouble / getInt32) and std::normal_distribution<double>.
#include <cstdio>
#include <cstdint>
#include <random>
#include "deterministicRandom.h"

int main() {
    std::mt19937_64 e64;
    for (int i = 0; i < 9999; i++) e64();
    printf("mt64_10000 %llu\n", (unsigned long long)e64());
    std::mt19937 e32;
    for (int i = 0; i < 9999; i++) e32();
    printf("mt32_10000 %u\n", (unsigned)e32());
    // Half cheetah validation episode 0 and 19: 9 qpos draws U(-0.1, 0.1), 9 qvel U(0, 0.1).
    for (uint64_t s : {6416846135168433ULL, 6416846135168433ULL + 19}) {
        std::mt19937_64 rng(s);
        printf("hc %llu", (unsigned long long)s);
        for (int i = 0; i < 9; i++) {
            Mutator::uniform_real_distribution<double> d(-0.1, 0.1);
            printf(" %.17g", d(rng));
        }
        for (int i = 0; i < 9; i++) {
            Mutator::uniform_real_distribution<double> d(0.0, 0.1);
            printf(" %.17g", d(rng));
        }
        printf("\n");
    }
    // Inverted double pendulum validation episode 0: 3 qpos draws U(-5e-3, 5e-3), getInt32,
    // then 3 normals N(0, 5e-3) from std::mt19937 seeded with it.
    {
        std::mt19937_64 rng(6416846135168433ULL);
        printf("idp");
        for (int i = 0; i < 3; i++) {
            Mutator::uniform_real_distribution<double> d(-5e-3, 5e-3);
            printf(" %.17g", d(rng));
        }
        Mutator::uniform_int_distribution<int32_t> di(0, 10000000);
        int32_t seed = di(rng);
        printf(" %d", seed);
        std::mt19937 g(seed);
        std::normal_distribution<double> n(0, 5e-3);
        for (int i = 0; i < 3; i++) printf(" %.17g", n(g));
        printf("\n");
    }
    // getInt32 over a range whose rejection can matter, from seed 1.
    {
        std::mt19937_64 rng(1);
        printf("int");
        for (int i = 0; i < 5; i++) {
            Mutator::uniform_int_distribution<int32_t> di(-3, 1000);
            printf(" %d", di(rng));
        }
        printf("\n");
    }
    return 0;
}
