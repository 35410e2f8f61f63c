#include <meniscus/checkpoint.hpp>
#include <meniscus/error.hpp>
#include <meniscus/output.hpp>

#include <cstring>
#include <fstream>
#include <sstream>

namespace meniscus {

namespace {

const char kMagic[] = "MENISCUS-CHECKPOINT-1\n";

struct Loaded {
  json header;
  std::string data;  // the binary blobs, in header order
};

Loaded load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "a readable checkpoint file", "no such file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  const std::size_t m = sizeof(kMagic) - 1;
  if (all.size() < m + 8 || all.compare(0, m, kMagic) != 0)
    throw InputError(path, "", "a Meniscus checkpoint (written by --checkpoint-every)", "another kind of file");
  std::uint64_t hlen;
  std::memcpy(&hlen, all.data() + m, 8);
  if (m + 8 + hlen > all.size()) throw InputError(path, "", "a complete checkpoint", "a truncated file");
  Loaded l;
  try {
    l.header = json::parse(all.substr(m + 8, hlen));
  } catch (const json::exception& e) {
    throw InputError(path, "", "a checkpoint header in JSON", std::string("a broken header: ") + e.what());
  }
  l.data = all.substr(m + 8 + hlen);
  return l;
}

template <class T>
void put(std::string& out, const T* p, std::size_t n) {
  out.append(reinterpret_cast<const char*>(p), n * sizeof(T));
}

}  // namespace

template <int D>
std::string checkpoint_bytes(const Simulation<D>& sim) {
  const auto& st = sim.store;
  const Index n = st.size();
  json fields = json::array();
  std::string blobs;
  for (const auto& name : st.names()) {
    const FieldKind k = st.kind(name);
    fields.push_back({{"name", name}, {"kind", to_string(k)}});
    if (k == FieldKind::Scalar) put(blobs, st.scalar(name), n);
    else if (k == FieldKind::Vector) put(blobs, st.vector(name)->data(), static_cast<std::size_t>(n) * D);
    else put(blobs, st.integer(name), n);
  }
  json header = {{"scene", sim.resolved}, {"dim", D}, {"particles", n}, {"t", sim.t}, {"step", sim.step}, {"dt", sim.dt},
                 {"globals", sim.globals}, {"fields", fields}};
  sim.neighbours.save(header, blobs, n);
  const std::string h = header.dump();
  std::string out(kMagic);
  const std::uint64_t hl = h.size();
  out.append(reinterpret_cast<const char*>(&hl), 8);
  out += h;
  out += blobs;
  return out;
}

template <int D>
void write_checkpoint(const std::string& path, const Simulation<D>& sim) {
  write_file_atomic(path, checkpoint_bytes(sim));
}

json checkpoint_scene(const std::string& path) { return load(path).header.at("scene"); }

template <int D>
void read_checkpoint(const std::string& path, Simulation<D>& sim) {
  Loaded l = load(path);
  const json& h = l.header;
  if (h.at("dim").get<int>() != D) throw InputError(path, "/dim", std::to_string(D), h.at("dim").dump());
  const Index n = h.at("particles").get<Index>();
  auto& st = sim.store;
  st.resize(n);
  std::size_t off = 0;
  auto take = [&](void* dst, std::size_t bytes) {
    if (off + bytes > l.data.size()) throw InputError(path, "", "a complete checkpoint", "a truncated file");
    std::memcpy(dst, l.data.data() + off, bytes);
    off += bytes;
  };
  std::vector<std::string> names;
  for (auto& f : h.at("fields")) {
    const std::string name = f.at("name").get<std::string>();
    if (!st.has(name))
      throw InputError(path, "/fields", "fields of the scheme in the checkpoint's scene", "'" + name + "', which it does not allocate");
    names.push_back(name);
    const FieldKind k = st.kind(name);
    if (k == FieldKind::Scalar) take(st.scalar(name), n * sizeof(double));
    else if (k == FieldKind::Vector) take(st.vector(name)->data(), static_cast<std::size_t>(n) * D * sizeof(double));
    else take(st.integer(name), n * sizeof(int));
  }
  if (names.size() != st.names().size()) throw InputError(path, "/fields", "every field of the scheme", "fewer fields");
  sim.t = h.at("t").get<double>();
  sim.step = h.at("step").get<long>();
  sim.dt = h.at("dt").get<double>();
  sim.globals = h.at("globals").get<std::map<std::string, double>>();
  sim.neighbours.restore(h, take, st.vector("x"), n);
}

template std::string checkpoint_bytes<2>(const Simulation<2>&);
template std::string checkpoint_bytes<3>(const Simulation<3>&);
template void write_checkpoint<2>(const std::string&, const Simulation<2>&);
template void write_checkpoint<3>(const std::string&, const Simulation<3>&);
template void read_checkpoint<2>(const std::string&, Simulation<2>&);
template void read_checkpoint<3>(const std::string&, Simulation<3>&);

}  // namespace meniscus
