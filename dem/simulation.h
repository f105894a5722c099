// One DEM model and its time loop.
#pragma once

#include <dem/bonds/bond_list.h>
#include <dem/bonds/bond_parameters.h>
#include <dem/bonds/breakage_events.h>
#include <dem/clumps/clump_template.h>
#include <dem/contact/force_model.h>
#include <dem/core/clump_store.h>
#include <dem/core/contact_list.h>
#include <dem/core/material.h>
#include <dem/core/particle_store.h>
#include <dem/search/neighbour_search.h>
#include <dem/walls/wall.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace dem
{
  /// The most particles any Simulation of this process held at a neighbour
  /// rebuild (initialize() makes one): what a run's peak memory is counted
  /// per.
  std::size_t largest_particle_count();
  void        reset_largest_particle_count();

  /// A run that diverged (NaN, excessive overlap, particles leaving the domain).
  class DivergenceError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// Settings of a Simulation. The contact law and the skin are fixed at
  /// initialize(); the rest may change between steps (stages of a test).
  template <int dim>
  struct SimulationSettings
  {
    /// One of contact_law_names().
    std::string contact_law = "linear";
    /// Body force per unit mass [m/s^2].
    Vector<dim> gravity = Vector<dim>::Zero();
    /// PFC local damping coefficient alpha: F_d = -alpha |F| sign(v) per degree of freedom.
    double local_damping = 0.0;
    /// Mass-proportional viscous damping: F_d = -c m v, M_d = -c I w [1/s].
    double viscous_damping = 0.0;
    /// Fixed time step [s]; 0 = automatic critical estimate times the safety factor.
    double time_step        = 0.0;
    double time_step_safety = 0.8;
    /// Verlet skin [m]; 0 = a quarter of the mean particle radius.
    double skin = 0.0;
    /// Reorder the particle arrays into cell order every this many rebuilds,
    /// and at the first one of a model of more than 4096 particles (0: never).
    unsigned int reorder_interval = 10;
    /// Stop with DivergenceError if an overlap exceeds this fraction of the smaller radius.
    double max_overlap_ratio = 0.5;
    /// If true, a particle whose centre leaves [domain_lower, domain_upper] stops the run.
    bool        check_domain = false;
    Vector<dim> domain_lower = Vector<dim>::Zero();
    Vector<dim> domain_upper = Vector<dim>::Zero();
    /// Keep the energy account (PFC `model mechanical energy on`): the contacts'
    /// strain energy and dissipation, the work of gravity and of the walls. Off,
    /// the time step does less work and moves every particle the same to the
    /// bit; energy() then refuses. (The damping's dissipation and the bonds'
    /// energies, small shares of the step, are kept either way.)
    bool track_energies = true;
    /// Keep each particle pair's contact force of the last step
    /// (contacts().force: 24 bytes per pair of the neighbour list in 3D), which
    /// the measurements of contact forces read (stress in a measurement
    /// region, force chains, the crushing criterion). Off, they refuse; the
    /// motion is the same to the bit either way.
    bool record_pair_forces = true;
  };

  /**
   * Energy account [J]. kinetic, strain and bond_strain are the present
   * values; the others accumulate from the start. Balance:
   * kinetic + strain + bond_strain + slip + dashpot + damping + bond_breakage
   *   = body_work + wall_work + external_work + initial energy.
   */
  struct EnergyAccount
  {
    double kinetic       = 0;
    double strain        = 0;
    double slip          = 0; ///< dissipated by friction
    double dashpot       = 0; ///< dissipated by contact dashpots
    double damping       = 0; ///< dissipated by local and viscous damping
    double body_work     = 0; ///< work of the body forces (gravity)
    double wall_work     = 0; ///< work of the walls on the particles
    double bond_strain   = 0; ///< elastic energy in the intact bonds
    double bond_breakage = 0; ///< strain energy released by bond breakage
    double external_work = 0; ///< work done from outside the model (a coupler's corrections)
  };

  /// Where a hook joins the cycle.
  enum class HookPoint
  {
    pre_force,  ///< after motion and neighbour update, before contact forces
    post_force, ///< after all forces, before damping and the velocity update
    end_of_step ///< after the velocity update (controllers, measurement, output)
  };

  /**
   * A DEM model of discs (dim = 2) or spheres (dim = 3) with walls, and its
   * cycle, in this fixed order (DESIGN.md section 1):
   *  1. positions from the mid-step velocities (central difference), walls moved;
   *  2. neighbour rebuild when anything moved more than half the Verlet skin;
   *  3. contact forces, bond forces and breakage, wall contacts, body forces;
   *  4. local and viscous damping, velocity update;
   *  5. end-of-step hooks (controllers, measurements, output).
   */
  template <int dim>
  class Simulation
  {
  public:
    explicit Simulation(SimulationSettings<dim> settings = {}) : settings_(std::move(settings)) {}

    ParticleStore<dim>     particles;
    std::vector<Wall<dim>> walls;
    std::vector<Material>  materials;
    /// Rigid clumps (docs/clumps.md); their pebbles are particles. Add them
    /// with add_clump() or replace_balls_by_clumps(); their velocities, spins
    /// (ClumpStore::set_spin) and fixity may be set by hand.
    ClumpStore<dim> clumps;

    using Orientation = typename RigidRotation<dim>::Orientation;

    const SimulationSettings<dim> &settings() const { return settings_; }

    /// Replace the settings. After initialize() the contact law and the skin
    /// must stay (std::logic_error otherwise); gravity, damping, time step and
    /// the divergence limits apply from the next step.
    void set_settings(SimulationSettings<dim> s);

    /// Check the model, build the force model and neighbour lists, choose the
    /// time step. Call after adding particles, walls and materials.
    void initialize();

    /// One cycle.
    void step();

    /// Run n cycles.
    void run(std::size_t n_steps)
    {
      for (std::size_t s = 0; s < n_steps; ++s)
        step();
    }

    /// Join `f` to the cycle at `where`; returns a handle for remove_hook().
    std::size_t add_hook(const HookPoint where, std::function<void(Simulation &)> f)
    {
      hooks_[static_cast<int>(where)].push_back({++last_hook_, std::move(f)});
      return last_hook_;
    }

    /// Take the hook of handle `h` out of the cycle (nothing if there is none).
    void remove_hook(const std::size_t h)
    {
      for (auto &list : hooks_)
        list.erase(std::remove_if(list.begin(), list.end(), [h](const auto &e) { return e.first == h; }),
                   list.end());
    }

    /// Take changes of `materials` (friction switched on, new stiffness) into
    /// account; contacts and their history are kept.
    void update_materials();

    /// Sum of the normal stiffnesses of the touching contacts on wall w [N/m].
    double wall_normal_stiffness(const std::size_t w) const { return walls[w].normal_stiffness; }

    /// Rebuild the neighbour lists at the next step (after particles were added,
    /// removed or moved by hand).
    void request_rebuild() { rebuild_requested_ = true; }

    /// No run advances by less: a time step below this is refused (a stiffness of
    /// 1e308 gives one of 1e-155 s, or 0).
    static constexpr double minimum_time_step = 1e-15;

    double      time() const { return time_; }
    std::size_t n_steps() const { return n_steps_; }
    double      time_step() const { return dt_; }
    /// The automatic estimate before the safety factor (0 with a fixed step).
    double      critical_time_step() const { return critical_dt_; }
    std::size_t n_rebuilds() const { return n_rebuilds_; }
    double      skin() const { return skin_; }

    /// Mean |unbalanced force| / mean |contact force| at the last step (PFC ratio).
    double unbalanced_ratio() const { return unbalanced_ratio_; }

    /// The energy account; std::logic_error if track_energies is off.
    EnergyAccount energy() const;
    /// Kinetic energy of the particles and clumps [J] (with or without the account).
    double kinetic_energy() const;

    const ContactList<dim>     &contacts() const { return contacts_; }
    const WallContactList<dim> &wall_contacts() const { return wall_contacts_; }
    /// Number of touching particle-particle and particle-wall contacts at the last step.
    std::size_t n_touching() const { return n_touching_; }
    /// Mean coordination number: 2 x particle contacts + wall contacts, per particle.
    double coordination_number() const;

    /// Bytes held by the model's arrays, by part.
    struct MemoryUse
    {
      std::size_t particles        = 0; ///< ParticleStore
      std::size_t pair_contacts    = 0; ///< ContactList: pair index, history, this step's forces
      std::size_t wall_contacts    = 0; ///< WallContactList
      std::size_t search           = 0; ///< NeighbourSearch grids
      std::size_t bonds_and_clumps = 0;
      std::size_t total() const
      {
        return particles + pair_contacts + wall_contacts + search + bonds_and_clumps;
      }
    };
    MemoryUse memory_use() const;

    /// Bytes held by particles, contacts and search grids: memory_use().total().
    std::size_t memory_bytes() const { return memory_use().total(); }

    /**
     * Write the whole state of the model to `file` (atomically): settings,
     * materials, walls, particles, contacts with their history, time, the
     * energy account and the counters of the cycle. restore_checkpoint() of
     * that file continues the run bit for bit as if it had never stopped.
     * Hooks are not saved: whoever added them adds them again.
     */
    void save_checkpoint(const std::string &file) const;

    /// Replace everything but the hooks by the state saved in `file`; throws
    /// std::runtime_error naming the file if it is not a checkpoint of a
    /// model of this dimension.
    void restore_checkpoint(const std::string &file);

    /// A wall's index by name; throws std::out_of_range.
    std::size_t wall_index(const std::string &name) const;

    /**
     * Bond the pairs chosen by `selection` with parallel bonds (PFC
     * `linearpbond`, docs/bonds.md); they act beside the contact law. The
     * strengths are drawn per bond from `parameters.seed`, pairs taken in
     * order of their particle ids, so the same model and seed give the same
     * bonds. Calls initialize() if that was not done; may be called at any
     * stage. Returns the number of bonds made. Throws std::invalid_argument
     * for bad parameters.
     */
    std::size_t install_parallel_bonds(const ParallelBondParameters &parameters,
                                       const BondSelection<dim>     &selection = {});

    /**
     * Bond the pairs chosen by `selection` with contact bonds (PFC
     * `linearcbond`): while intact, the pair's linear springs carry tension
     * and do not slip; broken, the pair is an ordinary contact. Needs a law
     * with linear springs (linear, rrlinear; std::invalid_argument otherwise).
     * Otherwise as install_parallel_bonds().
     */
    std::size_t install_contact_bonds(const ContactBondParameters &parameters,
                                      const BondSelection<dim>    &selection = {});

    /// All bonds, intact and broken, in installation order; their particles'
    /// local indices are valid until the next rebuild, their ids always.
    const BondList<dim> &bonds() const { return bonds_; }

    /// Every breakage so far, in the order they happened (io::write_breakage_events()).
    const std::vector<BreakageEvent<dim>> &breakage_events() const { return breakage_events_; }

    /// Number of bonds broken so far in `mode` (tension or shear).
    std::size_t n_broken_bonds(const BreakageMode mode) const
    {
      return mode == BreakageMode::tension ? n_broken_tension_
             : mode == BreakageMode::shear ? n_broken_shear_
                                           : 0;
    }

    /**
     * Add a rigid clump of `shape` (scaled as wanted) with its centroid at
     * `centroid` and its reference frame turned by `orientation`, of density
     * `density` [kg/m^3] (<= 0: the material's), at rest. Its pebbles become
     * particles of material `material` with the ids first_id, first_id + 1, ...
     * (0: the ids after the largest in use). Returns the clump's index. May be
     * called before initialize() or between steps. Throws
     * std::invalid_argument for an unknown material.
     */
    std::size_t add_clump(const ClumpTemplate<dim> &shape, const Vector<dim> &centroid,
                          const Orientation &orientation, std::uint16_t material, double density = 0,
                          std::uint64_t first_id = 0);

    /**
     * Replace free particles (balls) by clumps of `shape`, each scaled to the
     * ball's diameter (volume-equivalent, so of the same volume and, with the
     * ball's density, the same mass), with its centroid at the ball's centre,
     * turned at random (uniform over all orientations, drawn from `seed` in the
     * order of the balls' ids), with the ball's material, groups, fixity,
     * velocity and spin. Only balls that pass `filter` (empty: all) are
     * replaced. Their bonds are dropped. Returns the number of balls replaced.
     */
    std::size_t
    replace_balls_by_clumps(const ClumpTemplate<dim> &shape, std::uint64_t seed,
                            const std::function<bool(const ParticleStore<dim> &, std::size_t)> &filter = {});

    /**
     * Replace each free particle of local index in `parents` (a crushed grain,
     * docs/breakage.md) by n_fragments equal fragments of fragment_pattern(),
     * turned so that the first lies along the parent's entry of `axes` (empty:
     * the x axis). The fragments lie inside the parent and do not overlap each
     * other; each has the mass m/n (the last one m minus the others, so the
     * masses sum to m exactly) and so a density V_parent / (n V_fragment)
     * times the parent's; the disc or sphere inertia of that mass and radius;
     * the parent's velocity plus spin x offset and its spin; its material,
     * groups and fixity; new ids after the largest in use. Conserved: mass
     * and linear momentum (to round-off); angular momentum about the parent's
     * centroid in the fraction (sum I_k + m_k |d_k|^2) / I_parent (3/4 for two
     * discs); the kinetic energy does not grow. The other contacts keep their
     * shear history; the parents' contacts and bonds go. After initialize(),
     * the neighbour lists are rebuilt and an automatic time step chosen again
     * at once. Returns the number of fragments made. Throws std::invalid_argument for a pebble of a clump,
     * an index out of range or twice, or an unknown fragment count.
     */
    std::size_t replace_by_fragments(const std::vector<std::size_t> &parents, unsigned int n_fragments,
                                     const std::vector<Vector<dim>> &axes = {});

    /**
     * Remove the free particles of local index in `indices` (PFC's ball
     * delete: an assembly cut to a profile, a tunnel dug out). The others keep
     * their state, their order, the shear history of their contacts and their
     * bonds; the removed ones' contacts and bonds go. After initialize(), the
     * neighbour lists are rebuilt and an automatic time step chosen again at
     * once. Returns the mass removed [kg]. Throws std::invalid_argument, and
     * changes nothing, for a pebble of a clump, an index out of range or given
     * twice, or the removal of every particle after initialize().
     */
    double remove_particles(const std::vector<std::size_t> &indices);

    /**
     * Remove the clumps of index in `clump_indices` with all their pebbles
     * (a clump cut away with an assembly, dug out with a tunnel) and the
     * free particles of local index in `free_indices`, as remove_particles()
     * does. The other clumps keep their state and their order (their
     * indices close up). Returns the mass removed [kg]. Throws
     * std::invalid_argument, and changes nothing, for an index out of range
     * or given twice, a pebble among the free particles, or the removal of
     * every particle after initialize().
     */
    double remove_bodies(const std::vector<std::size_t> &clump_indices,
                         const std::vector<std::size_t> &free_indices = {});

    /// The particles' shares of mass and contact stiffness in a coupled model
    /// (COUPLING.md, section 2): alpha of the overlap band, 1 elsewhere, one
    /// per particle in (0, 1]. Mass and inertia become the share of the
    /// particle's own (gravity, the time step, the energies and checkpoints
    /// follow); each contact carries the mean share of its two particles, a
    /// wall contact the particle's. Setting them again replaces the old ones.
    /// Throws std::invalid_argument for a wrong count or value, and for a
    /// model with bonds or clumps.
    void set_shares(const std::vector<double> &shares);
    /// After the velocities of the particles `changed` were set from outside
    /// (a coupler's correction): the travel bound of the next steps follows
    /// their new speeds.
    void velocities_changed(const std::vector<std::size_t> &changed);
    /// After positions were moved from outside by up to `largest` [m]: the
    /// move counts in the travel since the last rebuild.
    void positions_moved(double largest) { particle_travel_ += largest; }
    /// The forces of the present positions (particles.force), without moving
    /// or stepping: at rest, the residual of a state that is to be held.
    void evaluate_forces();
    /// Work done on the particles from outside the model (a coupler's
    /// corrections) [J], kept in the energy account.
    void add_external_work(double work) { accumulated_.external_work += work; }

    /// Mass of all bodies, free particles and clumps [kg].
    double total_mass() const;

    /// Linear momentum of all bodies at the last mid-step [kg m/s].
    Vector<dim> linear_momentum() const;

  private:
    /// Sums over clumps for the velocity update.
    struct ClumpTotals
    {
      double       unbalanced_sum = 0, n_free = 0, damping = 0, max_speed2 = 0;
      long         bad_clump = -1;
      ClumpTotals &operator+=(const ClumpTotals &o);
    };
    /// Local pebble indices and ParticleStore::clump from the pebbles' ids.
    void link_pebbles();
    /// Pebble positions, velocities, spins and fixity from the clumps' state.
    void place_pebbles();
    /// Drop the pairs of pebbles of one clump from a neighbour list.
    void remove_pairs_within_clumps(PairIndex &index) const;
    /// Move the clumps and their pebbles over the step; returns the work of
    /// gravity and raises `travel` to the largest pebble displacement.
    double move_clumps(double &travel);
    /// The force and moment on each clump from its pebbles and gravity.
    void gather_clump_forces();
    /// Damping and the rigid-body velocity update of the clumps.
    ClumpTotals update_clump_velocities();
    /// Add the clumps' critical time steps to `dt` (k_tran, k_rot per particle).
    void clump_time_step(const std::vector<double> &k_tran, const std::vector<double> &k_rot,
                         double &dt) const;
    /// Check the clumps before the first step.
    void check_clumps() const;

    /// The force model of the materials and the law, checked for the pairs in use.
    void set_up_force_model();
    /// The fixed time step, or the safety factor times the critical estimate.
    void choose_time_step();
    /// The threads' shares of the particles: those of the pair kernel's
    /// blocks (ContactList::thread_shares), so that each thread updates the
    /// particles whose forces it summed; null (even shares) while the list is
    /// not built for the particles.
    const std::vector<std::size_t> *particle_shares() const;
    void                            move();
    bool                            needs_rebuild() const;
    void                            rebuild();
    void                            build_wall_candidates();
    void                            compute_forces();
    void                            update_velocities();
    double                          estimate_time_step() const;
    void                            check_state() const;
    void                            run_hooks(HookPoint where);
    /// Pairs (i, j) to bond, i the smaller id, sorted by ids.
    std::vector<std::pair<std::uint32_t, std::uint32_t>>
    bond_candidates(const BondSelection<dim> &selection) const;
    /// After bonds were added: gather lists, bonded contacts, time step.
    void bonds_added();
    /// Flag the contacts of the pairs that hold an intact contact bond.
    void mark_bonded_contacts();
    /// Record the bonds that broke in the last force evaluation.
    void record_breakages();

    SimulationSettings<dim>          settings_;
    std::unique_ptr<ForceModel<dim>> force_model_;
    NeighbourSearch<dim>             search_;
    ContactList<dim>                 contacts_;
    WallContactList<dim>             wall_contacts_;
    BondList<dim>                    bonds_;
    std::vector<BreakageEvent<dim>>  breakage_events_;
    std::size_t                      n_broken_tension_ = 0, n_broken_shear_ = 0;
    std::vector<std::pair<std::size_t, std::function<void(Simulation &)>>> hooks_[3];
    std::size_t                                                            last_hook_ = 0;
    std::vector<std::uint16_t> particle_materials_, wall_materials_;

    double      time_ = 0, dt_ = 0, critical_dt_ = 0, skin_ = 0;
    std::size_t n_steps_ = 0, n_rebuilds_ = 0, n_touching_ = 0;
    bool        rebuild_requested_ = true;
    bool        initialized_       = false;
    double      checked_time_step_ = 0; ///< the fixed step last compared with the critical one
    /// Bounds of the travel since the last rebuild [m].
    double particle_travel_ = 0, wall_travel_ = 0;
    /// Largest speed of the last velocity update [m/s].
    double        max_speed_        = 0;
    double        unbalanced_ratio_ = 0, mean_contact_force_ = 0;
    double        strain_energy_ = 0, bond_strain_energy_ = 0;
    EnergyAccount accumulated_;
    /// old_to_new of a removal: a removed particle.
    static constexpr std::uint32_t removed_particle = std::numeric_limits<std::uint32_t>::max();
    /// The indices of the particles kept when `removed_indices` go, in order,
    /// and each particle's new index (removed_particle for those that go);
    /// throws std::invalid_argument (naming `caller`) for a pebble of a clump
    /// not marked in `gone_clumps` or an index out of range or given twice.
    std::vector<std::uint32_t> kept_particles(const std::vector<std::size_t> &removed_indices,
                                              const std::string              &caller,
                                              std::vector<std::uint32_t>     &old_to_new,
                                              const std::vector<char>        &gone_clumps = {}) const;
    /// remove_particles() and remove_bodies(): the free particles
    /// `free_indices` and the clumps `clump_indices` with their pebbles go.
    double take_out(const std::vector<std::size_t> &free_indices,
                    const std::vector<std::size_t> &clump_indices, const std::string &caller);
    /// Keep the shear history of the kept particles' contacts for the rebuild
    /// that follows a removal (after initialize()).
    void carry_kept_history(const std::vector<std::uint32_t> &old_to_new);
    /// After particles were removed or added by a method of this class:
    /// rebuild at once (after initialize()), or forget the carried history.
    void particle_set_changed();
    /// Shear history of the contacts a replace_by_fragments() keeps, for the
    /// rebuild that follows it (keys in the new particle indices).
    std::vector<CarriedHistory<dim>> carried_pair_history_, carried_wall_history_;
  };
} // namespace dem
