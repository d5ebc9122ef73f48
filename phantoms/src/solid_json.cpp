// A solid as JSON: its primitives and its CSG tree.
#include <Eigen/LU>
#include <functional>
#include <nlohmann/json.hpp>

#include "phantoms/solid.h"
#include "rvbench/errors.h"
#include "solid_impl.h"

namespace rvbench::phantoms {
using namespace solid_detail;
using nlohmann::json;

json Solid::to_json() const {
  json prims = json::array();
  for (const auto& q : impl_->prims) {
    json j;
    j["kind"] = q.kind == Kind::Ellipsoid  ? "ellipsoid"
                : q.kind == Kind::Cylinder ? "cylinder"
                                           : "half_space";
    j["c"] = {q.c.x(), q.c.y(), q.c.z()};
    if (q.kind == Kind::HalfSpace) {
      j["n"] = {q.n.x(), q.n.y(), q.n.z()};
    } else {
      j["M"] = json::array();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) j["M"].push_back(q.M(r, c));
    }
    prims.push_back(j);
  }
  std::function<json(const Node&)> tree = [&](const Node& n) -> json {
    if (n.op == Node::Leaf) return n.prim;
    const char* op = n.op == Node::And ? "and" : n.op == Node::Or ? "or" : "minus";
    return json{{"op", op}, {"a", tree(*n.a)}, {"b", tree(*n.b)}};
  };
  return json{{"primitives", prims}, {"tree", tree(*impl_->root)}};
}

Solid Solid::from_json(const json& j) {
  try {
    auto impl = std::make_shared<Impl>();
    for (const auto& jp : j.at("primitives")) {
      Primitive p;
      const std::string kind = jp.at("kind").get<std::string>();
      p.c = Vector3d(jp.at("c")[0].get<double>(), jp.at("c")[1].get<double>(),
                     jp.at("c")[2].get<double>());
      if (kind == "half_space") {
        p.kind = Kind::HalfSpace;
        p.n = Vector3d(jp.at("n")[0].get<double>(), jp.at("n")[1].get<double>(),
                       jp.at("n")[2].get<double>());
      } else if (kind == "ellipsoid" || kind == "cylinder") {
        p.kind = kind == "ellipsoid" ? Kind::Ellipsoid : Kind::Cylinder;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            p.M(r, c) = jp.at("M").at(static_cast<std::size_t>(3 * r + c)).get<double>();
        if (std::abs(p.M.determinant()) < 1e-12)
          throw InvalidInputError("solid: singular primitive matrix");
      } else {
        throw InvalidInputError("solid: unknown primitive kind '" + kind + "'");
      }
      finish_primitive(p);
      impl->prims.push_back(p);
    }
    const int count = static_cast<int>(impl->prims.size());
    std::function<std::shared_ptr<const Node>(const json&)> tree =
        [&](const json& t) -> std::shared_ptr<const Node> {
      auto n = std::make_shared<Node>();
      if (t.is_number_integer()) {
        n->prim = t.get<int>();
        if (n->prim < 0 || n->prim >= count)
          throw InvalidInputError("solid: primitive index out of range");
        return n;
      }
      const std::string op = t.at("op").get<std::string>();
      n->op = op == "and"     ? Node::And
              : op == "or"    ? Node::Or
              : op == "minus" ? Node::Minus
                              : Node::Leaf;
      if (n->op == Node::Leaf) throw InvalidInputError("solid: unknown operation '" + op + "'");
      n->a = tree(t.at("a"));
      n->b = tree(t.at("b"));
      return n;
    };
    impl->root = tree(j.at("tree"));
    impl->crease_base = std::make_shared<Impl::CreaseBase>(impl->prims);
    return Solid(impl);
  } catch (const json::exception& e) {
    throw InvalidInputError(std::string("solid: malformed description (") + e.what() + ")");
  }
}

}  // namespace rvbench::phantoms
