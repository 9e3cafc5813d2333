// fastdds_peer: a ROS 2 peer on plain Fast DDS 2.x (Debian's libfastrtps), behaving on the wire as
// rmw_fastrtps_cpp does, used by nodes/tests/fastdds.rs against the vsr nodes.
//
// What "as rmw_fastrtps_cpp does" means here:
//  * names: topic "rt" + ROS name; service request topic "rq" + name + "Request", reply topic
//    "rr" + name + "Reply"; type names "pkg::msg::dds_::T_" / "pkg::srv::dds_::S_Request_" (from
//    vsr.idl through fastddsgen);
//  * Enhanced service mapping: no header in the payload. A client's request carries, as the
//    related sample identity (inline QoS), the GUID of its reply reader; the request's own sample
//    identity (writer GUID + sequence number) identifies it. A server answers with the related
//    sample identity set to the request's identity (with the writer GUID replaced by the client's
//    reply-reader GUID when the request named one), and a client takes the reply whose related
//    sample identity carries the sequence number of its request;
//  * ROS default QoS: reliable, volatile, keep-last 10, XCDR1 (plain CDR_LE, which RustDDS needs).
//
// Every wait is bounded. Each check prints "PASS name: ..." or "FAIL name: ..."; the exit status
// is 0 only if every check passed (and there was at least one).
//
// Usage: fastdds_peer EPISODE_S   (domain from ROS_DOMAIN_ID)

#include "vsrPubSubTypes.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastrtps/rtps/common/WriteParams.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <set>
#include <cstring>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::GUID_t;
using eprosima::fastrtps::rtps::SampleIdentity;
using eprosima::fastrtps::rtps::WriteParams;
using Clock = std::chrono::steady_clock;
namespace vm = vsr_msgs::msg::dds_;
namespace vs = vsr_msgs::srv::dds_;
namespace rs = rcl_interfaces::srv::dds_;

static int g_pass = 0, g_fail = 0;

static bool check(const std::string& name, bool ok, const std::string& detail)
{
    (ok ? g_pass : g_fail)++;
    std::printf("%s %s: %s\n", ok ? "PASS" : "FAIL", name.c_str(), detail.c_str());
    std::fflush(stdout);
    return ok;
}

static void info(const std::string& msg)
{
    std::printf("INFO %s\n", msg.c_str());
    std::fflush(stdout);
}

static std::string num(double v)
{
    char b[64];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

static bool deadline_passed(Clock::time_point end) { return Clock::now() >= end; }

// ROS 2 default QoS (rmw_qos_profile_default / services_default): reliable, volatile, keep-last 10.
// XCDR1 is set explicitly: RustDDS accepts only the plain CDR encapsulations.
static DataWriterQos writer_qos()
{
    DataWriterQos q = DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = RELIABLE_RELIABILITY_QOS;
    q.durability().kind = VOLATILE_DURABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = 10;
    q.representation().m_value.clear();
    q.representation().m_value.push_back(XCDR_DATA_REPRESENTATION);
    return q;
}

static DataReaderQos reader_qos()
{
    DataReaderQos q = DATAREADER_QOS_DEFAULT;
    q.reliability().kind = RELIABLE_RELIABILITY_QOS;
    q.durability().kind = VOLATILE_DURABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = 10;
    q.type_consistency().representation.m_value.clear();
    q.type_consistency().representation.m_value.push_back(XCDR_DATA_REPRESENTATION);
    return q;
}

// Prints every remote participant that comes or goes: the evidence when a check fails because
// discovery broke rather than because of a wrong answer.
struct DiscoveryLog : public DomainParticipantListener
{
    std::string who;
    explicit DiscoveryLog(const std::string& w) : who(w) {}
    void on_participant_discovery(DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& i) override
    {
        using I = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
        const char* what = i.status == I::DISCOVERED_PARTICIPANT ? "discovered"
                : i.status == I::REMOVED_PARTICIPANT             ? "removed"
                : i.status == I::DROPPED_PARTICIPANT             ? "dropped (lease expired)"
                                                                 : nullptr;
        if (!what) return;
        std::ostringstream g;
        g << i.info.m_guid.guidPrefix;
        info(who + ": participant " + g.str() + " '" + i.info.m_participantName.to_string() + "' " + what);
    }
};

// One participant with a publisher and a subscriber; topics and types are created on demand.
struct Participant
{
    DiscoveryLog log;
    DomainParticipant* dp = nullptr;
    Publisher* pub = nullptr;
    Subscriber* sub = nullptr;
    std::map<std::string, Topic*> topics;

    Participant(int domain, const std::string& name) : log(name)
    {
        DomainParticipantQos q = PARTICIPANT_QOS_DEFAULT;
        q.name(name);
        dp = DomainParticipantFactory::get_instance()->create_participant(domain, q, &log);
        if (!dp) {
            std::fprintf(stderr, "cannot create a participant on domain %d\n", domain);
            std::exit(2);
        }
        pub = dp->create_publisher(PUBLISHER_QOS_DEFAULT);
        sub = dp->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
    }

    // `type_name` overrides the type's own name (to send a look-alike type on the wire).
    // A TypeSupport owns its TopicDataType (a shared pointer): pass the same TypeSupport object
    // for every topic of one type, never a second one around the same raw pointer.
    Topic* topic(const std::string& dds_name, TypeSupport ts, const std::string& type_name = "")
    {
        auto it = topics.find(dds_name);
        if (it != topics.end()) return it->second;
        std::string tn = type_name.empty() ? ts.get_type_name() : type_name;
        dp->register_type(ts, tn);  // PRECONDITION_NOT_MET when already registered: fine
        Topic* t = dp->create_topic(dds_name, tn, TOPIC_QOS_DEFAULT);
        if (!t) {
            std::fprintf(stderr, "cannot create topic %s\n", dds_name.c_str());
            std::exit(2);
        }
        topics[dds_name] = t;
        return t;
    }
};

static bool wait_writer_matched(DataWriter* w, double secs)
{
    auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(secs));
    PublicationMatchedStatus st;
    while (!deadline_passed(end)) {
        w->get_publication_matched_status(st);
        if (st.current_count > 0) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
}

static bool wait_reader_matched(DataReader* r, double secs)
{
    auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(secs));
    SubscriptionMatchedStatus st;
    while (!deadline_passed(end)) {
        r->get_subscription_matched_status(st);
        if (st.current_count > 0) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
}

// A ROS 2 service client with the Enhanced mapping, as rmw_fastrtps_cpp's.
template <class ReqT, class RepT>
struct Client
{
    std::string service;
    DataWriter* writer;
    DataReader* reader;

    Client(Participant& p, const std::string& name, TypeSupport req_type, TypeSupport rep_type)
        : service(name)
    {
        writer = p.pub->create_datawriter(p.topic("rq" + name + "Request", req_type), writer_qos());
        reader = p.sub->create_datareader(p.topic("rr" + name + "Reply", rep_type), reader_qos());
    }

    // Both directions matched. The extra grace period covers the usual ROS 2 race: our side
    // sees the match before the server's reply writer has matched our reply reader, and a reply
    // sent before that goes to nobody.
    bool wait_for_service(double secs)
    {
        bool w = wait_writer_matched(writer, secs);
        bool r = w && wait_reader_matched(reader, secs);
        bool ok = w && r;
        if (ok) std::this_thread::sleep_for(std::chrono::milliseconds(500));
        if (!ok) {
            info(service + ": no server within " + num(secs) + " s (request writer matched=" + std::to_string(w) +
                    ", reply reader matched=" + std::to_string(r) + ")");
        }
        return ok;
    }

    // Sends one request; true and `out` filled when its reply came within `secs`.
    bool call(ReqT& req, RepT& out, double secs)
    {
        WriteParams wp;
        // rmw_fastrtps_cpp: the related sample identity of a request names the client's reply
        // reader, so that the server can address the reply to it.
        wp.related_sample_identity().writer_guid() = reader->guid();
        if (!writer->write(&req, wp)) {
            info(service + ": write failed");
            return false;
        }
        // Fast DDS filled in the identity it gave the request (our writer GUID + sequence number).
        const SampleIdentity sent = wp.sample_identity();
        auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(secs));
        while (!deadline_passed(end)) {
            reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100000000));
            RepT rep;
            SampleInfo si;
            while (reader->take_next_sample(&rep, &si) == ReturnCode_t::RETCODE_OK) {
                if (!si.valid_data) continue;
                const SampleIdentity& rel = si.related_sample_identity;
                // rmw_fastrtps_cpp accepts a reply addressed to either our reader or our writer.
                bool ours = (rel.writer_guid() == reader->guid() || rel.writer_guid() == sent.writer_guid()) &&
                        rel.sequence_number() == sent.sequence_number();
                if (ours) {
                    info(service + ": reply correlated by related_sample_identity (" +
                            (rel.writer_guid() == reader->guid() ? "our reply reader's GUID" : "our request writer's GUID") +
                            ", seq " + std::to_string(rel.sequence_number().to64long()) + ")");
                    out = rep;
                    return true;
                }
                info(service + ": ignored a reply for another request");
            }
        }
        return false;
    }
};

// Which readers a writer is matched with (their GUIDs, as instance handles).
struct MatchedReaders : public DataWriterListener
{
    std::mutex m;
    std::set<std::vector<uint8_t>> readers;
    void on_publication_matched(DataWriter*, const PublicationMatchedStatus& st) override
    {
        std::vector<uint8_t> h(16);
        for (int i = 0; i < 16; i++) h[i] = st.last_subscription_handle.value[i];
        std::lock_guard<std::mutex> g(m);
        if (st.current_count_change > 0) readers.insert(h);
        if (st.current_count_change < 0) readers.erase(h);
    }
    // True once a reader of participant `prefix` is matched (waits at most `secs`).
    bool wait_for_participant(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix, double secs)
    {
        auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(secs));
        do {
            {
                std::lock_guard<std::mutex> g(m);
                for (const auto& h : readers) {
                    if (std::memcmp(h.data(), prefix.value, 12) == 0) return true;
                }
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        } while (!deadline_passed(end));
        return false;
    }
};

// The peer's own GetGait server (Enhanced mapping, as rmw_fastrtps_cpp's), in its own thread.
struct GetGaitServer
{
    std::string service;
    DataReader* reader;
    DataWriter* writer;
    MatchedReaders matched;
    std::atomic<int> answered{0};
    std::atomic<bool> stop{false};
    std::thread th;

    GetGaitServer(Participant& p, const std::string& name, TypeSupport req_type, TypeSupport rep_type)
        : service(name)
    {
        reader = p.sub->create_datareader(p.topic("rq" + name + "Request", req_type), reader_qos());
        writer = p.pub->create_datawriter(p.topic("rr" + name + "Reply", rep_type), writer_qos(), &matched);
        th = std::thread([this] { run(); });
    }

    void run()
    {
        while (!stop) {
            reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100000000));
            vs::GetGait_Request_ req;
            SampleInfo si;
            while (reader->take_next_sample(&req, &si) == ReturnCode_t::RETCODE_OK) {
                if (!si.valid_data) continue;
                // The request's identity; when the client named its reply reader (rmw_fastrtps
                // clients do, ros2-client's do not), the reply goes to that GUID.
                SampleIdentity id = si.sample_identity;
                if (si.related_sample_identity.writer_guid() != GUID_t::unknown()) {
                    id.writer_guid() = si.related_sample_identity.writer_guid();
                }
                vs::GetGait_Response_ rep;
                rep.ok(true);
                rep.message("served by the Fast DDS peer");
                rep.source("fastdds");
                rep.archive_id("fastdds-" + req.terrain());
                rep.elite().fitness(4.25);
                rep.elite().cell(7);
                rep.elite().gait().genes({0.1, 0.2, 0.3, 0.4, 0.5});
                // The reply is volatile: written before our reply writer has matched the client's
                // reply reader, it is lost. rmw_fastrtps_cpp waits for the reader the request
                // names; ros2-client names none, so wait for any reader of the client's participant.
                if (!matched.wait_for_participant(si.sample_identity.writer_guid().guidPrefix, 10)) {
                    info(service + ": the client's reply reader did not match within 10 s; replying anyway");
                }
                WriteParams wp;
                wp.related_sample_identity(id);
                if (writer->write(&rep, wp)) {
                    answered++;
                    info("served " + service + " terrain=" + req.terrain());
                }
            }
        }
    }

    ~GetGaitServer()
    {
        stop = true;
        th.join();
    }
};

static bool near(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(b)); }

// get_parameters(episode_s, live, terrain) on a sim node, as `ros2 param get` does.
static void param_get(Participant& p, const std::string& check_name, const std::string& node, double episode,
        bool live, TypeSupport req_type, TypeSupport rep_type)
{
    Client<rs::GetParameters_Request_, rs::GetParameters_Response_> c(p, node + "/get_parameters", req_type, rep_type);
    rs::GetParameters_Response_ rep;
    bool have = false;
    if (c.wait_for_service(30)) {
        rs::GetParameters_Request_ q;
        q.names({"episode_s", "live", "terrain"});
        have = c.call(q, rep, 30);
    }
    const auto& v = rep.values();
    // rcl_interfaces/ParameterType: 1 bool, 3 double, 4 string.
    bool ok = have && v.size() == 3 && v[0].type() == 3 && near(v[0].double_value(), episode) && v[1].type() == 1 &&
            v[1].bool_value() == live && v[2].type() == 4 && v[2].string_value() == "flat";
    check(check_name, ok,
            have && v.size() == 3 ? node + ": episode_s=" + num(v[0].double_value()) + " (type " +
                                            std::to_string(v[0].type()) + ") live=" + std::to_string(v[1].bool_value()) +
                                            " terrain=" + v[2].string_value()
                                  : node + ": reply=" + std::to_string(have) + " values=" + std::to_string(v.size()));
}

int main(int argc, char** argv)
{
    if (argc != 2) {
        std::fprintf(stderr, "usage: fastdds_peer EPISODE_S\n");
        return 2;
    }
    const double episode = std::atof(argv[1]);
    const char* dom = std::getenv("ROS_DOMAIN_ID");
    const int domain = dom && *dom ? std::atoi(dom) : 0;
    Participant p(domain, "fastdds_peer");

    // Type supports (one instance each; the participant keeps them registered).
    TypeSupport t_state(new vm::RobotState_PubSubType());
    TypeSupport t_ggq(new vs::GetGait_Request_PubSubType());
    TypeSupport t_ggp(new vs::GetGait_Response_PubSubType());
    TypeSupport t_opq(new vs::Optimise_Request_PubSubType());
    TypeSupport t_opp(new vs::Optimise_Response_PubSubType());
    TypeSupport t_evq(new vs::Evaluate_Request_PubSubType());
    TypeSupport t_evp(new vs::Evaluate_Response_PubSubType());
    TypeSupport t_gpq(new rs::GetParameters_Request_PubSubType());
    TypeSupport t_gpp(new rs::GetParameters_Response_PubSubType());
    TypeSupport t_lpq(new rs::ListParameters_Request_PubSubType());
    TypeSupport t_lpp(new rs::ListParameters_Response_PubSubType());

    // Our own server first, so that the Rust client (started by the runner) can find it early.
    GetGaitServer server(p, "/fastdds_peer/get_gait", t_ggq, t_ggp);
    info("server up: " + server.service);  // run.sh starts the Rust client on this line

    // -- topic: the live robot of sim_1 on /vsr/robot_state.
    {
        DataReader* r = p.sub->create_datareader(p.topic("rt/vsr/robot_state", t_state), reader_qos());
        bool matched = wait_reader_matched(r, 30);
        std::vector<vm::RobotState_> got;
        auto end = Clock::now() + std::chrono::seconds(20);
        while (matched && got.size() < 3 && !deadline_passed(end)) {
            r->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100000000));
            vm::RobotState_ s;
            SampleInfo si;
            while (r->take_next_sample(&s, &si) == ReturnCode_t::RETCODE_OK) {
                if (si.valid_data) got.push_back(s);
            }
        }
        // sim_time restarts with every episode; the header stamp (accumulated sim time) grows.
        auto stamp = [](const vm::RobotState_& m) {
            return m.header().stamp().sec() + 1e-9 * m.header().stamp().nanosec();
        };
        bool ok = got.size() >= 3 && !got.back().voxels().empty() && !got.back().terrain().empty() &&
                !got.back().header().frame_id().empty() && !got.back().gait().genes().empty() &&
                stamp(got.back()) > stamp(got.front());
        std::string d = "matched=" + std::to_string(matched) + " samples=" + std::to_string(got.size());
        RequestedIncompatibleQosStatus iq;
        r->get_requested_incompatible_qos_status(iq);
        if (iq.total_count > 0) d += " incompatible-qos policy " + std::to_string(iq.last_policy_id);
        if (!got.empty()) {
            d += " terrain=" + got.back().terrain() + " voxels=" + std::to_string(got.back().voxels().size()) +
                    " frame=" + got.back().header().frame_id() + " stamps " + num(stamp(got.front())) + ".." +
                    num(stamp(got.back()));
        }
        check("topic-robot-state", ok, d);
        p.sub->delete_datareader(r);
    }

    // -- optimise: a tiny MAP-Elites run, answered when done (the optimiser evaluates on sim_1
    // and hands the archive to the repertoire).
    vs::Optimise_Response_ opt;
    bool have_opt = false;
    {
        Client<vs::Optimise_Request_, vs::Optimise_Response_> c(p, "/vsr/optimiser/optimise", t_opq, t_opp);
        if (c.wait_for_service(30)) {
            vs::Optimise_Request_ q;
            q.algorithm("map-elites");
            q.terrain("flat");
            q.budget(20);
            q.batch_size(10);
            q.seed(5);
            q.wait(true);
            have_opt = c.call(q, opt, 180);
        }
        const auto& s = opt.summary();
        check("optimise", have_opt && opt.ok() && !s.id().empty() && s.terrain() == "flat" && s.evaluations() == 20 &&
                        s.elites() >= 1 && std::isfinite(s.best_fitness()),
                have_opt ? "ok=" + std::to_string(opt.ok()) + " message='" + opt.message() + "' archive=" + s.id() +
                                " evaluations=" + std::to_string(s.evaluations()) + " elites=" +
                                std::to_string(s.elites()) + " best=" + num(s.best_fitness())
                         : std::string("no reply"));
    }

    // -- get_gait on the terrain just trained: the archive's best elite.
    Client<vs::GetGait_Request_, vs::GetGait_Response_> gg(p, "/vsr/repertoire/get_gait", t_ggq, t_ggp);
    vs::GetGait_Response_ gait;
    bool have_gait = false;
    if (gg.wait_for_service(30)) {
        vs::GetGait_Request_ q;
        q.terrain("flat");
        have_gait = gg.call(q, gait, 60);
    }
    check("get-gait", have_gait && gait.ok() && gait.source() == "archive" && gait.archive_id() == opt.summary().id() &&
                    near(gait.elite().fitness(), opt.summary().best_fitness()) && !gait.elite().gait().genes().empty(),
            have_gait ? "ok=" + std::to_string(gait.ok()) + " source=" + gait.source() + " archive=" +
                            gait.archive_id() + " fitness=" + num(gait.elite().fitness()) + " genes=" +
                            std::to_string(gait.elite().gait().genes().size())
                      : std::string("no reply"));

    // -- evaluate on sim_1: the elite again (the simulation is deterministic, so the same
    // fitness) and a second gait, answered in order.
    {
        Client<vs::Evaluate_Request_, vs::Evaluate_Response_> c(p, "/vsr/sim_1/evaluate", t_evq, t_evp);
        vs::Evaluate_Response_ rep;
        bool have = false;
        if (c.wait_for_service(30)) {
            vs::Evaluate_Request_ q;
            q.terrain("flat");
            q.duration(episode);
            vm::Gait_ other;
            other.genes({0.87, 0.77, 0.18, 0.10, 0.41});
            q.gaits({gait.elite().gait(), other});
            have = c.call(q, rep, 60);
        }
        bool ok = have && rep.ok() && rep.results().size() == 2 && rep.results()[0].ok() && rep.results()[1].ok() &&
                near(rep.results()[0].fitness(), gait.elite().fitness()) && rep.results()[0].steps() > 0;
        std::string d = "no reply";
        if (have) {
            d = "ok=" + std::to_string(rep.ok()) + " message='" + rep.message() + "' results=" +
                    std::to_string(rep.results().size());
            if (rep.results().size() == 2) {
                d += " fitness=" + num(rep.results()[0].fitness()) + " (elite " + num(gait.elite().fitness()) +
                        ") second=" + num(rep.results()[1].fitness());
            }
        }
        check("evaluate", ok, d);
    }

    // -- ros2 param parity: the parameter services of ros2-client (always Enhanced), on sim_1 and
    // on /cyc/sim_2, a sim node started with RMW_IMPLEMENTATION=rmw_cyclonedds_cpp: its own
    // services use the Cyclone mapping, its parameter services still the Enhanced one.
    param_get(p, "param-get", "/vsr/sim_1", episode, true, t_gpq, t_gpp);
    param_get(p, "param-get-cyclone-node", "/cyc/sim_2", episode, false, t_gpq, t_gpp);
    {
        Client<rs::ListParameters_Request_, rs::ListParameters_Response_> c(p, "/vsr/optimiser/list_parameters", t_lpq, t_lpp);
        rs::ListParameters_Response_ rep;
        bool have = false;
        if (c.wait_for_service(30)) {
            rs::ListParameters_Request_ q;
            q.depth(0);
            have = c.call(q, rep, 30);
        }
        const auto& n = rep.result().names();
        auto has = [&](const char* s) { return std::find(n.begin(), n.end(), s) != n.end(); };
        std::string all;
        for (const auto& s : n) all += (all.empty() ? "" : ",") + s;
        check("param-list", have && has("episode_s") && has("in_process") && has("use_sim_time"),
                have ? "names=" + all : std::string("no reply"));
    }

    // -- mapping mismatch: a second participant sends GetGait requests the way rmw_cyclonedds_cpp
    // does (16-byte header {client guid, seq} before the payload) under the same type name to our
    // Enhanced repertoire. They cannot be decoded; the node must log that once and keep serving.
    {
        Participant cy(domain, "cyclone_style_client");
        DataWriter* w = cy.pub->create_datawriter(
                cy.topic("rq/vsr/repertoire/get_gaitRequest", TypeSupport(new vs::CycloneGetGait_Request_PubSubType()),
                        "vsr_msgs::srv::dds_::GetGait_Request_"),
                writer_qos());
        bool matched = wait_writer_matched(w, 20);
        if (matched) std::this_thread::sleep_for(std::chrono::milliseconds(500));
        int sent = 0;
        for (int i = 1; matched && i <= 3; i++) {
            vs::CycloneGetGait_Request_ q;
            // Its low half, read as a CDR string length by an Enhanced server, is ~2.3e9 bytes.
            q.client_guid(0x0123456789abcdefULL);
            q.seq(i);
            q.terrain("flat");
            if (w->write(&q)) sent++;
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
        }
        // Reliable delivery of the three before the participant goes away.
        w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
        info("mismatch: sent " + std::to_string(sent) + " Cyclone-style get_gait requests (matched=" +
                std::to_string(matched) + ")");
        check("mismatch-sent", sent == 3, "sent=" + std::to_string(sent));

        // What `ros2 param get` on rmw_cyclonedds_cpp meets: Cyclone-style get_parameters to
        // /cyc/sim_2, a node running the Cyclone mapping. ros2-client serves parameters with the
        // Enhanced mapping only, so these requests cannot be decoded and get no reply. This pins
        // the limitation stated in the README; if they ever get a reply, update the README.
        // Three of them, as three `ros2 param get` calls: run.sh checks that sim_2 logs the
        // mismatch once, with a hint (param-mismatch-logged-once).
        DataWriter* pw = cy.pub->create_datawriter(
                cy.topic("rq/cyc/sim_2/get_parametersRequest", TypeSupport(new rs::CycloneGetParameters_Request_PubSubType()),
                        "rcl_interfaces::srv::dds_::GetParameters_Request_"),
                writer_qos());
        DataReader* pr = cy.sub->create_datareader(
                cy.topic("rr/cyc/sim_2/get_parametersReply", TypeSupport(new rs::CycloneGetParameters_Response_PubSubType()),
                        "rcl_interfaces::srv::dds_::GetParameters_Response_"),
                reader_qos());
        bool pm = wait_writer_matched(pw, 20) && wait_reader_matched(pr, 20);
        if (pm) std::this_thread::sleep_for(std::chrono::milliseconds(500));
        int psent_n = 0;
        for (int i = 1; pm && i <= 3; i++) {
            rs::CycloneGetParameters_Request_ pq;
            pq.client_guid(0x0123456789abcdefULL);
            pq.seq(i);
            pq.names({"episode_s"});
            if (pw->write(&pq)) psent_n++;
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
        }
        bool psent = psent_n == 3;
        bool replied = false;
        auto pend = Clock::now() + std::chrono::seconds(5);
        while (psent && !replied && !deadline_passed(pend)) {
            pr->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100000000));
            rs::CycloneGetParameters_Response_ r;
            SampleInfo si;
            while (pr->take_next_sample(&r, &si) == ReturnCode_t::RETCODE_OK) replied = replied || si.valid_data;
        }
        check("cyclone-param-limit", psent && !replied,
                std::string("3 Cyclone-style get_parameters to /cyc/sim_2: ") +
                        (!psent ? "not all sent (matched=" + std::to_string(pm) + ", sent=" +
                                          std::to_string(psent_n) + ")"
                                : replied ? "got a reply: the parameter services now follow the mapping, update the README"
                                          : "no reply within 5 s (ros2-client's parameter services are Enhanced only)"));
        pw->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
        cy.pub->delete_datawriter(w);
        cy.dp->delete_contained_entities();
        DomainParticipantFactory::get_instance()->delete_participant(cy.dp);
    }
    {
        // The repertoire still answers a correct (Enhanced) request afterwards.
        vs::GetGait_Request_ q;
        q.terrain("flat");
        vs::GetGait_Response_ rep;
        bool have = gg.call(q, rep, 30);
        check("mismatch-survived", have && rep.ok() && rep.archive_id() == gait.archive_id(),
                have ? "get_gait after the bad requests: ok=" + std::to_string(rep.ok()) + " archive=" + rep.archive_id()
                     : std::string("no reply after the bad requests"));
    }

    // -- ours as a client of a Fast DDS server: run.sh starts the Rust client (the fastdds test
    // binary re-entered as `fastdds_call_helper`: a vsr-ros node calling through ros2-client's
    // Client, not `vsr call`) once this server is up; here we only count what it answered.
    {
        auto end = Clock::now() + std::chrono::seconds(60);
        while (server.answered == 0 && !deadline_passed(end)) {
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
        // Let the reply reach the client before the participant goes away.
        server.writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
        check("serve", server.answered >= 1, "answered " + std::to_string(server.answered.load()) +
                        " request(s) on " + server.service);
    }

    std::printf("%d passed, %d failed\n", g_pass, g_fail);
    std::fflush(stdout);
    // Fast DDS tears down its threads at exit; skip explicit deletion of the remaining entities.
    std::_Exit(g_fail == 0 && g_pass > 0 ? 0 : 1);
}
